// External programs (gnuplot, ffmpeg; the tests start bbq itself) without a shell: a program
// is started with posix_spawnp from an argument vector, in a chosen working directory, so no
// file name, case id or flag value is ever parsed by a shell. Nothing but fds 0-2 is passed
// on to the child (fds 3 and above are closed in it).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>
#include <vector>

#include "bbq/io/errors.h"

namespace bbq {

// The program could not be started at all (not installed, not executable, a bad working
// directory or redirect): an IoError, told apart so that optional outputs (plots) can be
// skipped with a warning.
class StartError : public IoError {
 public:
  using IoError::IoError;
};

// Where a child's stdout or stderr goes.
struct Redirect {
  enum Kind { kNull, kInherit, kFile };
  Kind kind = kNull;
  std::string path;  // kFile: created or truncated; relative to the caller's working directory

  static Redirect Null() { return {kNull, {}}; }
  static Redirect Inherit() { return {kInherit, {}}; }
  static Redirect File(std::string p) { return {kFile, std::move(p)}; }
};

struct ProcessOptions {
  std::string cwd;          // the child's working directory; empty: the caller's
  bool stdin_pipe = false;  // true: Process::Write feeds the child's stdin; false: /dev/null
  // true: the child's stdout is a pipe the caller reads from Process::stdout_fd() (`out` is
  // then ignored); EOF on it means the child exited or closed its stdout.
  bool stdout_pipe = false;
  Redirect out = Redirect::Null();
  Redirect err = Redirect::Null();
};

// A started child process. argv[0] is the program (looked up in PATH when it has no '/').
class Process {
 public:
  // Throws StartError("cannot start '<program>': <reason>") if the program cannot be started
  // (not installed, not executable, `cwd` or a redirect file not usable).
  Process(const std::vector<std::string>& argv, const ProcessOptions& options = {});
  // Closes stdin and waits for the child if Wait() was not called.
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // Writes all n bytes to the child's stdin (needs options.stdin_pipe). Returns false if the
  // child no longer reads (it exited or closed stdin); never raises SIGPIPE in the caller.
  bool Write(const void* data, size_t n);
  // Closes the child's stdin and waits for it. Returns its exit status (0-255), or 128 + the
  // signal number if a signal ended it. Further calls return the same status.
  int Wait();
  // As Wait(), but if the child is still running `timeout_s` seconds (of elapsed time) after
  // this call it is killed (SIGKILL) and *timed_out (may be null) set: status 128 + 9.
  int WaitFor(double timeout_s, bool* timed_out = nullptr);
  // The read end of the child's stdout (options.stdout_pipe; close-on-exec, blocking), or -1.
  // Owned by the Process: closed by its destructor.
  int stdout_fd() const { return stdout_fd_; }
  // The child's process id while it has not been waited for, else -1.
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  int stdout_fd_ = -1;
  int status_ = -1;
};

// The first `lines` lines of a program's log file (its redirected stderr) joined by " | ", or
// "no message": for an error message about the program.
std::string LogHead(const std::string& path, int lines = 5);

// Starts `argv` and waits for it (stdin from /dev/null). Returns the exit status as Wait().
int RunProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {});

}  // namespace bbq
