// Progress reporting for long runs: a line rewritten in place on a terminal, plain lines at
// most every `interval_s` seconds otherwise (logs, CI). Always on stderr, and only on the
// root rank under MPI (parallel/comm.h).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "parallel/comm.h"

namespace uavarena::cli {

class Progress {
 public:
  explicit Progress(double interval_s = 10.0)
      : enabled_(parallel::world().is_root() && globally_enabled()),
        tty_(isatty(STDERR_FILENO)),
        interval_s_(tty_ ? 0.2 : interval_s),
        start_(Clock::now()) {}

  double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  // Shows `line` if enough time passed since the last one (or `force`).
  void update(const std::string& line, bool force = false) {
    if (!enabled_) return;
    latest_ = line;
    latest_shown_ = false;
    double now = elapsed_s();
    if (!force && now - last_ < interval_s_) return;
    last_ = now;
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
    shown_ = true;
    latest_shown_ = true;
  }

  // Shows the latest line if the interval held it back (so a finished run ends on its final
  // count, "eval: 200/200 episodes", not on its first), and ends the in-place line.
  void done() {
    if (enabled_ && !latest_.empty() && !latest_shown_) update(latest_, true);
    if (tty_ && shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

  // Off for the whole process (Python's in-process commands, unless asked for progress).
  static void set_enabled(bool on) { globally_enabled() = on; }

  // "1m23s" style duration.
  static std::string duration(double s) {
    if (!(s >= 0) || s > 1e7) return "?";
    int total = static_cast<int>(s + 0.5);
    char buf[32];
    if (total >= 3600)
      std::snprintf(buf, sizeof buf, "%dh%02dm", total / 3600, total / 60 % 60);
    else
      std::snprintf(buf, sizeof buf, "%dm%02ds", total / 60, total % 60);
    return buf;
  }

 private:
  using Clock = std::chrono::steady_clock;
  static bool& globally_enabled() {
    static bool on = true;
    return on;
  }
  bool enabled_;
  bool tty_;
  double interval_s_;
  Clock::time_point start_;
  double last_ = -1e9;
  bool shown_ = false;
  std::string latest_;         // the last line given to update()
  bool latest_shown_ = false;  // whether it was printed
};

}  // namespace uavarena::cli
