// SystemMonitor: how busy this process keeps the machine, per frame and over a window
// (thesis 4.1 and F8: CPU utilisation beside frame times; docs/design.md decision 2).
//
// Sources: getrusage(RUSAGE_SELF) for the process's CPU time (user + system, all threads,
// microsecond resolution), clock_gettime(CLOCK_THREAD_CPUTIME_ID) and
// getrusage(RUSAGE_THREAD) for the calling (submitting) thread, std::chrono::steady_clock
// for wall time, and /proc/self/stat (proc(5)) for the thread count, resident memory and
// the kernel's tick-resolution utime/stime, which cross-check getrusage.
//
// Units: CPU utilisation is in percent of one core, so it lies in [0, cores * 100] where
// cores is the number of CPUs this process may run on (sched_getaffinity, which is what
// `frameplan bench --pin` sets). It is not clamped: a value outside that range would be
// a measurement fault, and the tests check for it.
//
// On llvmpipe the "GPU" is the rasterizer threads of this same process (docs/design.md 2), so
// an interval splits into
//   thread_cpu_ms       the submitting thread's own CPU time (GL calls, driver, vertex work),
//   other_threads_cpu_ms  CPU time of every other thread of the process (the llvmpipe
//                       rasterizer threads, plus any worker pool the frame uses),
//   thread_wait_ms      wall time the submitting thread did not run: wall - thread CPU,
//                       which for a frame is the time it was blocked in glFinish (and any
//                       implicit flush) waiting for the rasterizer threads, plus time it
//                       was preempted (thread_involuntary_switches counts that).
#pragma once

#include <cstdint>
#include <deque>
#include <string>

namespace frameplan::measure {

// The /proc/[pid]/stat fields used here (proc(5) numbering).
struct ProcStat {
  std::string comm;        // (2), without the parentheses
  char state = '?';        // (3)
  double utime_s = 0;      // (14) / sysconf(_SC_CLK_TCK)
  double stime_s = 0;      // (15) / sysconf(_SC_CLK_TCK)
  int num_threads = 0;     // (20)
  std::int64_t rss_bytes = 0;  // (24) pages * page size
};

// Parses the text of a stat file. `source` names it in errors. The command name may hold
// spaces and parentheses (it runs to the last ')'). Throws std::invalid_argument naming
// the source and the field (e.g. "field 14 (utime)") that is missing or not a number.
ProcStat parse_proc_stat(const std::string& text, const std::string& source);
// Reads and parses a stat file (default: this process). Throws std::invalid_argument
// when it cannot be read.
ProcStat read_proc_stat(const std::string& path = "/proc/self/stat");

// One reading of all clocks.
struct CpuClock {
  double wall_s = 0;          // steady clock
  double process_cpu_s = 0;   // getrusage(RUSAGE_SELF): user + system, all threads
  double thread_cpu_s = 0;    // CLOCK_THREAD_CPUTIME_ID of the calling thread
  std::int64_t thread_voluntary_switches = 0;    // RUSAGE_THREAD ru_nvcsw (blocking waits)
  std::int64_t thread_involuntary_switches = 0;  // RUSAGE_THREAD ru_nivcsw (preemption)
};
CpuClock read_cpu_clock();

// CPUs this process may run on (sched_getaffinity; at least 1).
int usable_cores();

// One interval (begin() .. end()), e.g. one frame.
struct IntervalLoad {
  double wall_ms = 0;
  double process_cpu_ms = 0;
  double thread_cpu_ms = 0;
  double other_threads_cpu_ms = 0;  // process - thread (>= 0 up to clock resolution)
  double thread_wait_ms = 0;        // max(0, wall - thread CPU)
  double cpu_percent = 0;           // 100 * process CPU / wall: [0, cores * 100]
  std::int64_t thread_voluntary_switches = 0;
  std::int64_t thread_involuntary_switches = 0;
};

// Over the last `window_frames` intervals (fewer at the start).
struct WindowLoad {
  int intervals = 0;
  double cpu_percent_min = 0;
  double cpu_percent_max = 0;
  double cpu_percent_avg = 0;  // mean of the intervals' percentages
};

struct SystemMonitorSettings {
  int window_frames = 30;  // in [1, 100000]
  void validate() const;   // throws std::invalid_argument naming the field
};

class SystemMonitor {
 public:
  explicit SystemMonitor(const SystemMonitorSettings& settings = {});

  int cores() const { return cores_; }
  // Marks the start of an interval on the calling thread.
  void begin();
  // Ends the interval begun on this thread, adds it to the window and returns it.
  // Calling end() without begin() is a programmer error (std::logic_error).
  IntervalLoad end();
  WindowLoad window() const;
  // Drops the window's intervals (e.g. after a rebuild, which is not a frame).
  void reset_window();

 private:
  SystemMonitorSettings settings_;
  int cores_ = 1;
  bool started_ = false;
  CpuClock start_;
  std::deque<double> window_;
};

}  // namespace frameplan::measure
