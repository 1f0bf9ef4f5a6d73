// Progress of a long run on stderr. On a terminal one line, redrawn at most every 0.2 s:
//   "label  123/10000  1.2%  4.1/s  elapsed 30 s  eta 2400 s"
// Otherwise (a log file, a scheduler's output) the same as plain lines, one every 10 % of the
// run and at least one a minute. Note() prints a line of its own (a crashed case) on either.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace bbq::app {

class Progress {
 public:
  Progress(std::string label, size_t total)
      : label_(std::move(label)),
        total_(total),
        tty_(isatty(fileno(stderr))),
        start_(std::chrono::steady_clock::now()),
        last_(start_) {}
  void Step(size_t n = 1) {
    done_ += n;
    const int pct = Percent();
    const auto now = std::chrono::steady_clock::now();
    const bool due = tty_ ? now - last_ >= std::chrono::milliseconds(200) || done_ == total_
                          : pct / 10 != last_pct_ / 10 || now - last_ >= std::chrono::seconds(60);
    if (!due) return;
    last_ = now;
    last_pct_ = pct;
    Print(now);
  }
  // A line of its own between the progress lines.
  void Note(const std::string& text) {
    std::fprintf(stderr, "%s%s\n", tty_ && shown_ ? "\r\033[K" : "", text.c_str());
    if (tty_ && shown_) Print(std::chrono::steady_clock::now());
  }
  void Done() {
    if (tty_ && shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  int Percent() const { return total_ ? static_cast<int>(100 * done_ / total_) : 100; }
  void Print(std::chrono::steady_clock::time_point now) {
    const int pct = Percent();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
    const double eta = done_ ? elapsed * (total_ - done_) / done_ : 0.0;
    std::fprintf(stderr, "%s%s  %zu/%zu  %3d%%  %.2f/s  elapsed %.0f s  eta %.0f s%s",
                 tty_ ? "\r" : "", label_.c_str(), done_, total_, pct, rate, elapsed, eta,
                 tty_ ? "   " : "\n");
    shown_ = true;
  }

  std::string label_;
  size_t total_, done_ = 0;
  bool tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  int last_pct_ = -1;
};

}  // namespace bbq::app
