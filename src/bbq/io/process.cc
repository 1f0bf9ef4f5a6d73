#include "bbq/io/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

extern char** environ;

namespace bbq {
namespace {

// posix_spawn's own objects, released on every path.
struct SpawnSetup {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  SpawnSetup() {
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
};

int Redirected(posix_spawn_file_actions_t* a, int fd, const Redirect& r) {
  switch (r.kind) {
    case Redirect::kInherit:
      return 0;
    case Redirect::kNull:
      return posix_spawn_file_actions_addopen(a, fd, "/dev/null", O_WRONLY, 0);
    case Redirect::kFile:
      return posix_spawn_file_actions_addopen(a, fd, r.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                              0666);
  }
  return EINVAL;
}

// waitpid's status as an exit status: 0-255, or 128 + the signal that ended the child.
int ExitStatus(int st) {
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

std::string CannotStart(const std::string& program, int err) {
  return "cannot start '" + program + "': " + std::strerror(err);
}

}  // namespace

Process::Process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  if (argv.empty() || argv[0].empty()) throw StartError("cannot start a program without a name");
  const std::string& program = argv[0];
  SpawnSetup s;
  int pipe_fds[2] = {-1, -1}, out_fds[2] = {-1, -1};
  // Closes whatever pipe end is open (-1: none) and throws.
  auto fail = [&](int err) {
    for (int fd : {pipe_fds[0], pipe_fds[1], out_fds[0], out_fds[1]})
      if (fd >= 0) close(fd);
    throw StartError(CannotStart(program, err));
  };
  if (options.stdin_pipe && pipe2(pipe_fds, O_CLOEXEC) != 0) fail(errno);
  if (options.stdout_pipe && pipe2(out_fds, O_CLOEXEC) != 0) fail(errno);
  // The redirect files open relative to the caller's working directory, before the chdir.
  int rc =
      options.stdin_pipe
          ? posix_spawn_file_actions_adddup2(&s.actions, pipe_fds[0], STDIN_FILENO)
          : posix_spawn_file_actions_addopen(&s.actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  if (rc == 0)
    rc = options.stdout_pipe
             ? posix_spawn_file_actions_adddup2(&s.actions, out_fds[1], STDOUT_FILENO)
             : Redirected(&s.actions, STDOUT_FILENO, options.out);
  if (rc == 0) rc = Redirected(&s.actions, STDERR_FILENO, options.err);
  if (rc == 0) rc = posix_spawn_file_actions_addclosefrom_np(&s.actions, STDERR_FILENO + 1);
  if (rc == 0 && !options.cwd.empty())
    rc = posix_spawn_file_actions_addchdir_np(&s.actions, options.cwd.c_str());
  // The child starts with no blocked signals and SIGPIPE at its default action.
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  if (rc == 0) rc = posix_spawnattr_setsigmask(&s.attr, &none);
  if (rc == 0) rc = posix_spawnattr_setsigdefault(&s.attr, &defaults);
  if (rc == 0)
    rc = posix_spawnattr_setflags(&s.attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  if (rc != 0) fail(rc);

  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // glibc reports a failed chdir, open or exec in the child as posix_spawnp's result.
  rc = posix_spawnp(&pid_, program.c_str(), &s.actions, &s.attr, args.data(), environ);
  if (rc != 0) {
    pid_ = -1;
    fail(rc);
  }
  if (options.stdin_pipe) {
    close(pipe_fds[0]);
    stdin_fd_ = pipe_fds[1];
  }
  if (options.stdout_pipe) {
    close(out_fds[1]);
    stdout_fd_ = out_fds[0];
  }
}

Process::~Process() {
  Wait();
  if (stdout_fd_ >= 0) close(stdout_fd_);
}

bool Process::Write(const void* data, size_t n) {
  if (stdin_fd_ < 0) return false;
  // SIGPIPE blocked in this thread while writing; one raised by a closed pipe is consumed.
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  const char* p = static_cast<const char*>(data);
  bool ok = true;
  while (n > 0) {
    const ssize_t w = write(stdin_fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  if (!ok && errno == EPIPE) {
    const timespec zero{0, 0};
    sigset_t pending;
    sigpending(&pending);
    if (sigismember(&pending, SIGPIPE) && !sigismember(&old, SIGPIPE))
      sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

int Process::WaitFor(double timeout_s, bool* timed_out) {
  if (timed_out) *timed_out = false;
  if (stdin_fd_ >= 0) {
    close(stdin_fd_);
    stdin_fd_ = -1;
  }
  if (pid_ < 0) return status_;
  timespec now{}, deadline{};
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  const double end = deadline.tv_sec + 1e-9 * deadline.tv_nsec + timeout_s;
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      status_ = ExitStatus(st);
      return status_;
    }
    if (r < 0 && errno != EINTR) break;
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (now.tv_sec + 1e-9 * now.tv_nsec >= end) {
      kill(pid_, SIGKILL);
      if (timed_out) *timed_out = true;
      break;
    }
    const timespec nap{0, 2'000'000};  // 2 ms
    nanosleep(&nap, nullptr);
  }
  return Wait();
}

int Process::Wait() {
  if (stdin_fd_ >= 0) {
    close(stdin_fd_);
    stdin_fd_ = -1;
  }
  if (pid_ < 0) return status_;
  int st = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &st, 0);
  } while (r < 0 && errno == EINTR);
  pid_ = -1;
  if (r < 0)
    status_ = 128 + SIGKILL;  // cannot happen for our own child; reported as a failure
  else
    status_ = ExitStatus(st);
  return status_;
}

int RunProcess(const std::vector<std::string>& argv, const ProcessOptions& options) {
  ProcessOptions o = options;
  o.stdin_pipe = false;
  Process p(argv, o);
  return p.Wait();
}

std::string LogHead(const std::string& path, int lines) {
  std::ifstream f(path);
  std::string line, text;
  for (int i = 0; i < lines && std::getline(f, line); ++i) text += (i ? " | " : "") + line;
  return text.empty() ? "no message" : text;
}

}  // namespace bbq
