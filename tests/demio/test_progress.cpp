#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "grains/demio/progress.h"

using namespace grains::dem;

namespace {
std::string slurp(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  char buf[256];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, f)) s.append(buf, n);
  return s;
}
}  // namespace

TEST(Progress, FormatsDurationsAndRates) {
  EXPECT_EQ(format_duration(0), "0:00");
  EXPECT_EQ(format_duration(4.4), "0:04");
  EXPECT_EQ(format_duration(725), "12:05");
  EXPECT_EQ(format_duration(3723), "1:02:03");
  EXPECT_EQ(format_duration(-1), "--:--");
  EXPECT_EQ(format_duration(1.0 / 0.0), "--:--");
  EXPECT_EQ(format_rate(950), "950");
  EXPECT_EQ(format_rate(12.5), "12.5");
  EXPECT_EQ(format_rate(1234), "1.23k");
  EXPECT_EQ(format_rate(999.7), "1k");
  EXPECT_EQ(format_rate(45.6e6), "45.6M");
}

TEST(Progress, LineShowsBarPercentCountRateAndEta) {
  ProgressState s{"settle", "steps", 4500, 10000, 3.0, 1500, false};
  const std::string line = format_progress_line(s, 100);
  EXPECT_EQ(line.find("settle ["), 0u) << line;
  EXPECT_NE(line.find(" 45.0%"), std::string::npos) << line;
  EXPECT_NE(line.find("4500/10000 steps"), std::string::npos) << line;
  EXPECT_NE(line.find("1.5k steps/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 0:04"), std::string::npos) << line;  // 5500 / 1500 = 3.7 s
  EXPECT_LE(line.size(), 100u);
  // 45 % of the bar is filled
  const auto open = line.find('['), close = line.find(']');
  const std::string bar = line.substr(open + 1, close - open - 1);
  EXPECT_EQ(std::count(bar.begin(), bar.end(), '#'), static_cast<long>(bar.size() * 45 / 100));
}

TEST(Progress, NarrowLinesDropTheBarAndUnknownTotalsShowCounts) {
  ProgressState s{"fit", "grains", 3, 120, 10, 0.3, false};
  const std::string narrow = format_progress_line(s, 40);
  EXPECT_EQ(narrow.find('['), std::string::npos) << narrow;
  EXPECT_LE(narrow.size(), 40u);
  ProgressState u{"run", "steps", 777, 0, 1, 777, false};
  const std::string line = format_progress_line(u, 80);
  EXPECT_EQ(line, "run 777 steps  777 steps/s");
  ProgressState f{"run", "steps", 10, 10, 125, 0.08, true};
  EXPECT_NE(format_progress_line(f, 80).find("in 2:05"), std::string::npos);
  EXPECT_EQ(format_progress_line(f, 80).find("ETA"), std::string::npos);
}

TEST(Progress, NotATerminalPrintsOnlyTheFinalLine) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar(1000, {"stage", "steps", 0.0, f, 0, 80});
    for (std::uint64_t i = 1; i <= 1000; ++i) bar.update(i);
  }  // destructor finishes
  const std::string out = slurp(f);
  std::fclose(f);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("1000/1000 steps"), std::string::npos) << out;
  EXPECT_NE(out.find("100.0%"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos);
}

TEST(Progress, TerminalRedrawsAreThrottled) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar(1000000, {"stage", "steps", 3600.0, f, 1, 80});  // at most one redraw per hour
  for (std::uint64_t i = 1; i <= 100000; ++i) bar.update(i);
  bar.finish();
  bar.finish();  // idempotent
  const std::string out = slurp(f);
  std::fclose(f);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\r'), 1) << out;  // the final line only
  EXPECT_EQ(out.back(), '\n');
  std::FILE* g = std::tmpfile();
  ProgressBar fast(100, {"s", "steps", 0.0, g, 1, 80});
  for (std::uint64_t i = 1; i <= 5; ++i) fast.update(i);
  fast.finish();
  const std::string out2 = slurp(g);
  std::fclose(g);
  EXPECT_GE(std::count(out2.begin(), out2.end(), '\r'), 2) << out2;
}
