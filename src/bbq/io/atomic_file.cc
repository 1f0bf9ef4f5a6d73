#include "bbq/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <streambuf>
#include <vector>

#include "bbq/io/errors.h"

namespace bbq {
namespace fs = std::filesystem;
namespace {

std::atomic<unsigned long> temp_counter{0};

// The file a write to `path` lands in: a symbolic link is written through.
fs::path Target(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
  const fs::path t = fs::weakly_canonical(path, ec);
  return ec ? path : t;
}

// An existing device, pipe or socket: written in place, never replaced.
bool IsSpecial(const fs::path& target) {
  struct stat st;
  return stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

bool IsFolder(const fs::path& target) {
  struct stat st;
  return stat(target.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool WriteAll(int fd, const char* p, size_t n, int* err) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      *err = errno;
      return false;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

// A buffered stream onto a file descriptor that keeps the first write error (errno).
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd), buf_(1 << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }
  int error() const { return err_; }
  // Writes out the buffer; false on a write error (error() tells which).
  bool Drain() {
    if (err_) return false;
    const size_t n = static_cast<size_t>(pptr() - pbase());
    if (n && !WriteAll(fd_, pbase(), n, &err_)) return false;
    setp(buf_.data(), buf_.data() + buf_.size());
    return true;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!Drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return Drain() ? 0 : -1; }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n > epptr() - pptr()) {
      if (!Drain()) return 0;
      if (n >= static_cast<std::streamsize>(buf_.size()))
        return WriteAll(fd_, s, static_cast<size_t>(n), &err_) ? n : 0;
    }
    std::memcpy(pptr(), s, static_cast<size_t>(n));
    pbump(static_cast<int>(n));
    return n;
  }

 private:
  int fd_;
  int err_ = 0;
  std::vector<char> buf_;
};

}  // namespace

void ThrowWriteError(const fs::path& path, int err) {
  throw IoError("cannot write " + path.string() + ": " + std::strerror(err));
}

fs::path TemporaryPath(const fs::path& path) {
  return path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(getpid()) +
                               "-" + std::to_string(++temp_counter));
}

bool IsTemporaryOf(const std::string& file_name, const std::string& name) {
  const std::string prefix = "." + name + ".tmp-";
  return file_name.size() > prefix.size() && file_name.compare(0, prefix.size(), prefix) == 0;
}

struct AtomicFile::Impl {
  fs::path target, temp;  // temp empty: written in place (a device or pipe)
  int fd = -1;
  bool committed = false;
  std::unique_ptr<FdBuf> buf;
  std::unique_ptr<std::ostream> os;

  void Close() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)), impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.target = Target(path_);
  if (IsFolder(I.target)) ThrowWriteError(path_, EISDIR);
  if (IsSpecial(I.target)) {
    I.fd = ::open(I.target.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (I.fd < 0) ThrowWriteError(path_, errno);
  } else {
    for (int attempt = 0; I.fd < 0; ++attempt) {
      I.temp = TemporaryPath(I.target);
      I.fd = ::open(I.temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (I.fd < 0 && (errno != EEXIST || attempt > 100)) ThrowWriteError(path_, errno);
    }
  }
  I.buf = std::make_unique<FdBuf>(I.fd);
  I.os = std::make_unique<std::ostream>(I.buf.get());
}

AtomicFile::~AtomicFile() {
  Impl& I = *impl_;
  I.Close();
  if (!I.committed && !I.temp.empty()) ::unlink(I.temp.c_str());
}

std::ostream& AtomicFile::stream() {
  return *impl_->os;
}

void AtomicFile::Commit() {
  Impl& I = *impl_;
  if (I.committed || I.fd < 0)
    throw std::logic_error("AtomicFile::Commit twice: " + path_.string());
  int err = 0;
  if (!I.buf->Drain()) err = I.buf->error();
  if (::close(I.fd) != 0 && !err) err = errno;
  I.fd = -1;
  if (!err && !I.temp.empty() && std::rename(I.temp.c_str(), I.target.c_str()) != 0) err = errno;
  if (err) {
    if (!I.temp.empty()) ::unlink(I.temp.c_str());
    I.committed = true;  // nothing left to remove
    ThrowWriteError(path_, err);
  }
  I.committed = true;
}

void WriteFileAtomic(const fs::path& path, std::string_view content) {
  AtomicFile f(path);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.Commit();
}

AtomicOutput::AtomicOutput(fs::path path) : path_(Target(path)) {
  if (IsFolder(path_)) ThrowWriteError(path, EISDIR);
  temp_ = TemporaryPath(path_);
}

AtomicOutput::~AtomicOutput() {
  if (!done_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicOutput::Commit() {
  done_ = true;
  struct stat st;
  if (stat(temp_.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) {
    std::error_code ec;
    fs::remove(temp_, ec);
    throw IoError("cannot write " + path_.string() + ": the program wrote no file");
  }
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(temp_, ec);
    ThrowWriteError(path_, err);
  }
}

}  // namespace bbq
