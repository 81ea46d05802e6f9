#include "grains/demio/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <sys/ioctl.h>
#include <unistd.h>

namespace grains::dem {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const auto t = static_cast<unsigned long long>(std::llround(s));
  char buf[48];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%llu:%02llu:%02llu", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%llu:%02llu", t / 60, t % 60);
  return buf;
}

std::string format_rate(double r) {
  if (!std::isfinite(r) || r < 0) return "?";
  const char* suffix[] = {"", "k", "M", "G", "T"};
  int k = 0;
  // 999.5 and up would print as "1e+03" with %.3g: move to the next suffix instead.
  while (k < 4 && r >= 999.5) {
    r /= 1000;
    ++k;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g%s", r, suffix[k]);
  return buf;
}

std::string format_progress_line(const ProgressState& s, int width) {
  const bool known = s.total > 0;
  std::string head = s.label.empty() ? "" : s.label + " ";
  std::string tail;
  char buf[96];
  if (known) {
    const double frac = std::min(1.0, static_cast<double>(s.done) / static_cast<double>(s.total));
    std::snprintf(buf, sizeof buf, " %5.1f%%  %llu/%llu %s", 100 * frac,
                  static_cast<unsigned long long>(s.done), static_cast<unsigned long long>(s.total),
                  s.unit.c_str());
  } else {
    std::snprintf(buf, sizeof buf, "%llu %s", static_cast<unsigned long long>(s.done), s.unit.c_str());
  }
  tail += buf;
  if (s.rate > 0) tail += "  " + format_rate(s.rate) + " " + s.unit + "/s";
  if (s.final)
    tail += "  in " + format_duration(s.elapsed_s);
  else if (known && s.rate > 0 && s.done <= s.total)
    tail += "  ETA " + format_duration(static_cast<double>(s.total - s.done) / s.rate);
  else if (known)
    tail += "  ETA --:--";
  std::string line = head;
  if (known) {
    // The bar takes what is left of the width; below 10 cells it is not worth showing.
    const int room = width - static_cast<int>(head.size() + tail.size()) - 2;
    if (room >= 10) {
      const int cells = std::min(room, 40);
      const double frac = std::min(1.0, static_cast<double>(s.done) / static_cast<double>(s.total));
      const int full = static_cast<int>(std::floor(frac * cells));
      line.push_back('[');
      line.append(static_cast<std::size_t>(full), '#');
      line.append(static_cast<std::size_t>(cells - full), '-');
      line.push_back(']');
    } else if (!line.empty()) {
      line.pop_back();
    }
  }
  line += tail;
  if (width > 0 && static_cast<int>(line.size()) > width) line.resize(static_cast<std::size_t>(width));
  return line;
}

ProgressBar::ProgressBar(std::uint64_t total, Options options) : opt_(std::move(options)) {
  if (!opt_.stream) opt_.stream = stderr;
  state_.label = opt_.label;
  state_.unit = opt_.unit;
  state_.total = total;
  tty_ = opt_.terminal < 0 ? ::isatty(::fileno(opt_.stream)) == 1 : opt_.terminal == 1;
  width_ = opt_.width;
  if (width_ <= 0) {
    width_ = 80;
    winsize ws{};
    if (tty_ && ::ioctl(::fileno(opt_.stream), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 20)
      width_ = ws.ws_col;
    else if (const char* c = std::getenv("COLUMNS"); c && std::atoi(c) > 20)
      width_ = std::atoi(c);
  }
  start_ = last_draw_ = Clock::now();
}

ProgressBar::~ProgressBar() {
  if (!finished_) finish();
}

void ProgressBar::update(std::uint64_t done) {
  state_.done = done;
  if (!tty_ || finished_) return;
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_draw_).count() < opt_.min_interval_s) return;
  const double t = std::chrono::duration<double>(now - start_).count();
  const double dt = t - last_t_;
  if (dt > 0 && done >= last_done_) {
    const double inst = static_cast<double>(done - last_done_) / dt;
    // Exponential smoothing: a stage that speeds up (packing settles) or slows down shows it
    // within a few redraws, without the ETA jumping at every one.
    state_.rate = state_.rate > 0 ? 0.7 * state_.rate + 0.3 * inst : inst;
  }
  last_done_ = done;
  last_t_ = t;
  state_.elapsed_s = t;
  last_draw_ = now;
  draw(false);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  state_.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  state_.rate = state_.elapsed_s > 0 ? static_cast<double>(state_.done) / state_.elapsed_s : 0;
  state_.final = true;
  draw(true);
}

void ProgressBar::draw(bool final) {
  const std::string line = format_progress_line(state_, width_ - 1);
  if (tty_) {
    // Pad over the previous, possibly longer, line; \r keeps the cursor on one line.
    std::string pad(drawn_len_ > line.size() ? drawn_len_ - line.size() : 0, ' ');
    std::fprintf(opt_.stream, "\r%s%s%s", line.c_str(), pad.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(opt_.stream, "%s\n", line.c_str());
  }
  std::fflush(opt_.stream);
  drawn_len_ = line.size();
}

}  // namespace grains::dem
