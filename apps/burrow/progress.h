#pragma once

// A progress bar on a terminal, a line now and then otherwise (a log file gets one line every
// ten seconds of wall time, and the last).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>

namespace burrow::cli {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(std::string command)
      : command_(std::move(command)), tty_(::isatty(STDERR_FILENO) != 0), start_(Clock::now()) {}
  ProgressPrinter(const ProgressPrinter&) = delete;
  ProgressPrinter& operator=(const ProgressPrinter&) = delete;

  // `fraction` of the run done (clamped to [0, 1]) and what to say about it.
  void operator()(double fraction, const std::string& line) {
    const double frac = std::clamp(fraction, 0.0, 1.0);
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    if (tty_) {
      const int width = 24;
      const int filled = static_cast<int>(std::lround(frac * width));
      std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, '-') << "] "
                << line << std::flush;
    } else if (wall - last_print_ >= 10.0 || frac >= 1.0) {
      last_print_ = wall;
      std::cerr << command_ << ": " << line << std::endl;
    }
  }
  ~ProgressPrinter() {
    if (tty_) std::cerr << std::endl;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_;
  bool tty_;
  Clock::time_point start_;
  double last_print_ = -1e9;
};

}  // namespace burrow::cli
