#pragma once
// A progress bar on stderr for runs that take more than a second of host time: it appears only
// after the first second (short runs print nothing) and only on a terminal (CI logs stay clean).
// The wall clock here paces the display only; the simulation never reads it.
#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace comanip::sim {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool enabled = isatty(STDERR_FILENO) != 0)
      : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { done(); }

  void update(double fraction) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 1.0 || now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    constexpr int kWidth = 40;
    const int filled = static_cast<int>(fraction * kWidth + 0.5);
    const double eta = fraction > 1e-6 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "\r%s [%s%s] %3.0f %%  %.0f s left ", label_.c_str(), std::string(static_cast<std::size_t>(filled), '#').c_str(),
                 std::string(static_cast<std::size_t>(kWidth - filled), ' ').c_str(), 100.0 * fraction, eta);
    shown_ = true;
  }
  void done() {
    if (shown_) std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 70, "");
    shown_ = false;
  }

 private:
  std::string label_;
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_{};
};

}  // namespace comanip::sim
