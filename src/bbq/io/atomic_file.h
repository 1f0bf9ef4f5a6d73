// Output files that are complete or not there at all (README "Command line"). A file is
// written under a temporary name in its own folder, ".<name>.tmp-<pid>-<n>", and renamed to
// its name when complete; on any error, or when the writer is dropped without Commit(), the
// temporary is removed and the file (or the one from before) is left as it was.
//
// A path that names an existing device or pipe (/dev/null, /dev/stdout, /dev/full) is written
// in place, since it cannot be replaced; its write errors are reported all the same. A symbolic
// link is written through (its target is replaced). Every failure throws IoError naming the
// path and the reason (strerror): "cannot write <path>: <reason>".
#pragma once

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace bbq {

// The temporary name for `path`: ".<name>.tmp-<pid>-<n>" in the same folder (n counts up
// within the process, so threads never share one).
std::filesystem::path TemporaryPath(const std::filesystem::path& path);
// Whether `file_name` is a temporary name of a file called `name` (left by a killed run).
bool IsTemporaryOf(const std::string& file_name, const std::string& name);

// A file bbq writes itself, through stream().
class AtomicFile {
 public:
  // Creates the temporary. Throws IoError (the folder is missing or not writable, the path
  // is a folder, ...).
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();  // without Commit(): removes the temporary
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream();
  // Flushes, closes and renames the temporary to the path. Throws IoError on a failed write,
  // close or rename (the temporary is removed). Commit twice is a logic error.
  void Commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  std::filesystem::path path_;
  std::unique_ptr<Impl> impl_;
};

// Writes `content` to `path` atomically (AtomicFile). Throws IoError.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// A file another program (gnuplot, ffmpeg) writes: it writes temp(), Commit() renames that to
// path(). Dropped without Commit(), the temporary is removed.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::filesystem::path path);
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temp() const { return temp_; }
  // Throws IoError if the program left no file at temp() or the rename fails.
  void Commit();

 private:
  std::filesystem::path path_, temp_;
  bool done_ = false;
};

// "cannot write <path>: <strerror(err)>" as an IoError.
[[noreturn]] void ThrowWriteError(const std::filesystem::path& path, int err);

}  // namespace bbq
