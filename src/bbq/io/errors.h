// The error kinds the command line maps to exit codes (README "Exit codes"):
//   UsageError  a flag, a config value, a case file's header or a request the user must fix  -> 2
//   IoError     a file or folder that cannot be read or written (path and reason in what())   -> 3
// ConfigError (system/config.h) is a UsageError. Anything else that escapes a verb is an internal
// error (exit 4). "Ran, but some plan or episode failed" is not an exception: a verb returns 1.
#pragma once

#include <stdexcept>
#include <string>

namespace bbq {

class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit codes of `bbq` (documented in the README).
enum ExitCode : int {
  kExitOk = 0,        // did what was asked; every plan / episode succeeded
  kExitFailed = 1,    // ran, but some plan or episode failed (batch: any case)
  kExitUsage = 2,     // bad command line, config, case file or request
  kExitIo = 3,        // a file could not be read or written
  kExitInternal = 4,  // an unexpected error inside bbq (a bug: please report it)
};

}  // namespace bbq
