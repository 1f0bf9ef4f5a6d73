// A progress line on stderr for long runs: "label  123/10000  1.2%  eta 35 s".
// Silent when stderr is not a terminal, except for a line every 10 %.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace bbq::app {

class Progress {
 public:
  Progress(std::string label, size_t total)
      : label_(std::move(label)), total_(total), tty_(isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()) {}
  void Step(size_t n = 1) {
    done_ += n;
    const int pct = total_ ? static_cast<int>(100 * done_ / total_) : 100;
    const auto now = std::chrono::steady_clock::now();
    if (tty_ ? now - last_ < std::chrono::milliseconds(200) : pct / 10 == last_pct_ / 10) return;
    last_ = now;
    last_pct_ = pct;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done_ ? elapsed * (total_ - done_) / done_ : 0.0;
    std::fprintf(stderr, "%s%s  %zu/%zu  %3d%%  elapsed %.0f s  eta %.0f s%s", tty_ ? "\r" : "",
                 label_.c_str(), done_, total_, pct, elapsed, eta, tty_ ? "   " : "\n");
  }
  void Done() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  std::string label_;
  size_t total_, done_ = 0;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_{};
  int last_pct_ = -1;
};

}  // namespace bbq::app
