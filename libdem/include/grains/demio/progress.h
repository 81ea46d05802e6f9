// A terminal progress line (count, rate, ETA) for long loops: DEM stages (steps) and batch
// fitting (grains). Writes to stderr, throttled; when stderr is not a terminal (a log file,
// CI) it stays silent until finish(), which prints one final line, so logs are not flooded.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace grains::dem {

// What one progress line shows. total == 0 means unknown (no bar, no ETA).
struct ProgressState {
  std::string label;           // e.g. "settle", "fit"
  std::string unit = "steps";  // plural noun for the counted items
  std::uint64_t done = 0;
  std::uint64_t total = 0;
  double elapsed_s = 0;        // since start
  double rate = 0;             // items per second (smoothed); <= 0: not known yet
  bool final = false;          // the last line: shows the total time instead of an ETA
};

// "settle [#########-----------]  45.0%  4500/10000 steps  1.23k steps/s  ETA 0:04" (at most
// `width` characters: the bar shrinks, and is dropped below a minimum). Pure, for tests.
std::string format_progress_line(const ProgressState& s, int width = 80);
// "0:04", "12:05", "1:02:03"; "--:--" for a negative or non-finite value.
std::string format_duration(double seconds);
// 3 significant digits with k/M/G suffixes: "950", "1.23k", "45.6M".
std::string format_rate(double per_second);

class ProgressBar {
 public:
  struct Options {
    std::string label;
    std::string unit = "steps";
    double min_interval_s = 0.1;  // at most 10 redraws per second
    // Where to draw; nullptr means stderr. Tests pass a tmpfile().
    std::FILE* stream = nullptr;
    // -1: ask isatty(stream); 0: behave as a log (final line only); 1: as a terminal.
    int terminal = -1;
    int width = 0;  // 0: the terminal's width ($COLUMNS or ioctl), else 80
  };
  ProgressBar(std::uint64_t total, Options options);
  explicit ProgressBar(std::uint64_t total) : ProgressBar(total, Options{}) {}
  ~ProgressBar();  // calls finish() if it was not called
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Cheap enough to call every step: one clock read, and a redraw only when min_interval_s
  // has passed.
  void update(std::uint64_t done);
  void set_total(std::uint64_t total) { state_.total = total; }
  // Prints the final line (also when not a terminal), once; later calls do nothing.
  void finish();
  const ProgressState& state() const { return state_; }

 private:
  void draw(bool final);
  using Clock = std::chrono::steady_clock;
  Options opt_;
  ProgressState state_;
  Clock::time_point start_, last_draw_;
  std::uint64_t last_done_ = 0;
  double last_t_ = 0;
  bool tty_ = false, finished_ = false;
  int width_ = 80;
  std::size_t drawn_len_ = 0;
};

}  // namespace grains::dem
