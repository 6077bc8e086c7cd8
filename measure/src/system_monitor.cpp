#include "frameplan/measure/system_monitor.h"

#include <sched.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace frameplan::measure {
namespace {

double seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
}

}  // namespace

ProcStat parse_proc_stat(const std::string& text, const std::string& source) {
  const std::size_t open = text.find('(');
  const std::size_t close = text.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) {
    throw std::invalid_argument(source + ": field 2 (comm): expected a command name in parentheses");
  }
  ProcStat out;
  out.comm = text.substr(open + 1, close - open - 1);
  // Fields 3.. follow the ')'; fields[0] is field 3.
  std::istringstream rest(text.substr(close + 1));
  std::vector<std::string> fields;
  for (std::string f; rest >> f;) fields.push_back(f);
  auto field = [&](int number, const char* name) -> const std::string& {
    const std::size_t i = static_cast<std::size_t>(number - 3);
    if (i >= fields.size()) {
      throw std::invalid_argument(source + ": field " + std::to_string(number) + " (" + name +
                                  "): missing (the line has " + std::to_string(fields.size() + 2) +
                                  " fields)");
    }
    return fields[i];
  };
  auto number = [&](int n, const char* name) -> long long {
    const std::string& f = field(n, name);
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(f, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != f.size() || used == 0) {
      throw std::invalid_argument(source + ": field " + std::to_string(n) + " (" + name +
                                  "): expected a whole number, got \"" + f + "\"");
    }
    return v;
  };
  const std::string& state = field(3, "state");
  if (state.size() != 1) {
    throw std::invalid_argument(source + ": field 3 (state): expected one letter, got \"" + state + "\"");
  }
  out.state = state[0];
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  out.utime_s = static_cast<double>(number(14, "utime")) / ticks;
  out.stime_s = static_cast<double>(number(15, "stime")) / ticks;
  out.num_threads = static_cast<int>(number(20, "num_threads"));
  out.rss_bytes = static_cast<std::int64_t>(number(24, "rss")) * static_cast<std::int64_t>(sysconf(_SC_PAGESIZE));
  return out;
}

ProcStat read_proc_stat(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  if (!in || !std::getline(in, text)) {
    throw std::invalid_argument(path + ": cannot read the process status file");
  }
  return parse_proc_stat(text, path);
}

CpuClock read_cpu_clock() {
  CpuClock c;
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  c.process_cpu_s = seconds(self.ru_utime) + seconds(self.ru_stime);
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  c.thread_cpu_s = static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  rusage thread{};
  getrusage(RUSAGE_THREAD, &thread);
  c.thread_voluntary_switches = thread.ru_nvcsw;
  c.thread_involuntary_switches = thread.ru_nivcsw;
  return c;
}

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
}

void SystemMonitorSettings::validate() const {
  if (window_frames < 1 || window_frames > 100000) {
    throw std::invalid_argument("SystemMonitorSettings.window_frames: expected a whole number in [1, 100000], got " +
                                std::to_string(window_frames));
  }
}

SystemMonitor::SystemMonitor(const SystemMonitorSettings& settings) : settings_(settings), cores_(usable_cores()) {
  settings_.validate();
}

void SystemMonitor::begin() {
  start_ = read_cpu_clock();
  started_ = true;
}

IntervalLoad SystemMonitor::end() {
  if (!started_) throw std::logic_error("SystemMonitor::end() without begin()");
  const CpuClock now = read_cpu_clock();
  started_ = false;
  IntervalLoad l;
  l.wall_ms = 1e3 * (now.wall_s - start_.wall_s);
  l.process_cpu_ms = 1e3 * (now.process_cpu_s - start_.process_cpu_s);
  l.thread_cpu_ms = 1e3 * (now.thread_cpu_s - start_.thread_cpu_s);
  l.other_threads_cpu_ms = std::max(0.0, l.process_cpu_ms - l.thread_cpu_ms);
  l.thread_wait_ms = std::max(0.0, l.wall_ms - l.thread_cpu_ms);
  l.cpu_percent = l.wall_ms > 0 ? 100.0 * l.process_cpu_ms / l.wall_ms : 0.0;
  l.thread_voluntary_switches = now.thread_voluntary_switches - start_.thread_voluntary_switches;
  l.thread_involuntary_switches = now.thread_involuntary_switches - start_.thread_involuntary_switches;
  window_.push_back(l.cpu_percent);
  while (static_cast<int>(window_.size()) > settings_.window_frames) window_.pop_front();
  return l;
}

WindowLoad SystemMonitor::window() const {
  WindowLoad w;
  w.intervals = static_cast<int>(window_.size());
  if (window_.empty()) return w;
  w.cpu_percent_min = *std::min_element(window_.begin(), window_.end());
  w.cpu_percent_max = *std::max_element(window_.begin(), window_.end());
  double sum = 0;
  for (double v : window_) sum += v;
  w.cpu_percent_avg = sum / static_cast<double>(window_.size());
  return w;
}

void SystemMonitor::reset_window() { window_.clear(); }

}  // namespace frameplan::measure
