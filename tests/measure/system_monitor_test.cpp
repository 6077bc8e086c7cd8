// SystemMonitor (measure/system_monitor.h): /proc/self/stat parsing, CPU utilisation in
// [0, cores * 100], the window's min/max/average, and getrusage agreeing with /proc.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "frameplan/measure/system_monitor.h"

namespace frameplan::measure {
namespace {

// Spins the calling thread until it has used `ms` of its own CPU time.
void burn_thread_cpu(double ms) {
  const double start = read_cpu_clock().thread_cpu_s;
  volatile double x = 1.0;
  while (1e3 * (read_cpu_clock().thread_cpu_s - start) < ms) {
    for (int i = 0; i < 10000; ++i) x = x * 1.0000001 + 1e-9;
  }
}

TEST(ProcStat, ParsesACommandNameWithSpacesAndParentheses) {
  // 52 fields as Linux 5.x writes them; comm "(a b) c".
  const std::string line =
      "4242 ((a b) c) R 1 4242 4242 0 -1 4194304 1000 0 0 0 250 50 0 0 20 0 7 0 12345 "
      "100000000 2560 18446744073709551615 1 1 0 0 0 0 0 0 0 0 0 0 17 1 0 0 0 0 0 0 0 0 0 0 0 0 0";
  const ProcStat s = parse_proc_stat(line, "test-stat");
  EXPECT_EQ(s.comm, "(a b) c");
  EXPECT_EQ(s.state, 'R');
  const double tick = 1.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  EXPECT_NEAR(s.utime_s, 250 * tick, 1e-12);
  EXPECT_NEAR(s.stime_s, 50 * tick, 1e-12);
  EXPECT_EQ(s.num_threads, 7);
  EXPECT_EQ(s.rss_bytes, 2560 * static_cast<std::int64_t>(sysconf(_SC_PAGESIZE)));
}

TEST(ProcStat, MalformedLinesNameTheSourceAndField) {
  auto message = [](const std::string& text) {
    try {
      parse_proc_stat(text, "bad-stat");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("1 (x) R 1 2 3").find("bad-stat: field 14 (utime): missing"), std::string::npos)
      << message("1 (x) R 1 2 3");
  EXPECT_NE(message("1 (x) R 1 1 1 0 -1 0 0 0 0 0 ten 5 0 0 20 0 1 0 1 1 1").find("field 14 (utime): expected a whole number"),
            std::string::npos);
  EXPECT_NE(message("no parentheses here").find("field 2 (comm)"), std::string::npos);
  EXPECT_THROW(read_proc_stat("/nonexistent/stat"), std::invalid_argument);
}

TEST(ProcStat, ThisProcessIsReadable) {
  const ProcStat s = read_proc_stat();
  EXPECT_GE(s.num_threads, 1);
  EXPECT_GT(s.rss_bytes, 0);
  EXPECT_TRUE(s.state == 'R' || s.state == 'S') << s.state;
}

TEST(SystemMonitor, UtilisationIsWithinZeroAndCoresTimesHundred) {
  SystemMonitor monitor({.window_frames = 4});
  ASSERT_GE(monitor.cores(), 1);
  const double limit = 100.0 * monitor.cores();
  // Tolerance on the upper bound: 1% for getrusage's microsecond and the steady clock's
  // reads not being simultaneous.
  for (int threads : {1, 2, 3}) {
    monitor.begin();
    std::vector<std::thread> workers;
    for (int t = 1; t < threads; ++t) workers.emplace_back([] { burn_thread_cpu(30); });
    burn_thread_cpu(30);
    for (auto& w : workers) w.join();
    const IntervalLoad l = monitor.end();
    EXPECT_GE(l.cpu_percent, 0.0);
    EXPECT_LE(l.cpu_percent, limit * 1.01) << threads << " threads";
    // The calling thread burned 30 ms of its own CPU: the process used at least that.
    EXPECT_GE(l.thread_cpu_ms, 30.0);
    EXPECT_GE(l.process_cpu_ms, l.thread_cpu_ms - 0.01);
    EXPECT_GE(l.wall_ms, l.thread_cpu_ms - 0.01);
    EXPECT_NEAR(l.other_threads_cpu_ms, std::max(0.0, l.process_cpu_ms - l.thread_cpu_ms), 1e-9);
    EXPECT_NEAR(l.thread_wait_ms, std::max(0.0, l.wall_ms - l.thread_cpu_ms), 1e-9);
    if (threads > 1) {
      EXPECT_GE(l.other_threads_cpu_ms, 30.0 * (threads - 1) - 1.0);
    }
  }
  // A sleeping interval: close to 0% (nothing runs but this test's own bookkeeping).
  monitor.begin();
  std::this_thread::sleep_for(std::chrono::milliseconds(40));
  const IntervalLoad idle = monitor.end();
  EXPECT_GE(idle.cpu_percent, 0.0);
  EXPECT_LT(idle.cpu_percent, 20.0);
  EXPECT_GE(idle.thread_wait_ms, 35.0);
  EXPECT_GE(idle.thread_voluntary_switches, 1);  // sleeping is a voluntary switch
}

TEST(SystemMonitor, WindowKeepsTheLastIntervalsMinMaxAverage) {
  SystemMonitor monitor({.window_frames = 3});
  EXPECT_EQ(monitor.window().intervals, 0);
  std::vector<double> seen;
  for (int i = 0; i < 5; ++i) {
    monitor.begin();
    if (i % 2 == 0) {
      burn_thread_cpu(10);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    seen.push_back(monitor.end().cpu_percent);
  }
  const WindowLoad w = monitor.window();
  ASSERT_EQ(w.intervals, 3);
  const std::vector<double> last(seen.end() - 3, seen.end());
  EXPECT_DOUBLE_EQ(w.cpu_percent_min, *std::min_element(last.begin(), last.end()));
  EXPECT_DOUBLE_EQ(w.cpu_percent_max, *std::max_element(last.begin(), last.end()));
  EXPECT_NEAR(w.cpu_percent_avg, (last[0] + last[1] + last[2]) / 3, 1e-9);
  EXPECT_GT(w.cpu_percent_max, w.cpu_percent_min);  // busy and idle intervals differ
  monitor.reset_window();
  EXPECT_EQ(monitor.window().intervals, 0);
  EXPECT_THROW(monitor.end(), std::logic_error);
  EXPECT_THROW(SystemMonitor({.window_frames = 0}), std::invalid_argument);
}

TEST(SystemMonitor, GetrusageAgreesWithProcSelfStat) {
  burn_thread_cpu(60);
  const CpuClock c = read_cpu_clock();
  const ProcStat s = read_proc_stat();
  // Tolerance: /proc counts in clock ticks (10 ms at USER_HZ 100) and splits user/system
  // by sampling; allow 3 ticks.
  const double tick = 1.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  EXPECT_NEAR(s.utime_s + s.stime_s, c.process_cpu_s, 3 * tick);
}

}  // namespace
}  // namespace frameplan::measure
