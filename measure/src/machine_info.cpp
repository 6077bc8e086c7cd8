// This machine and this run as the database records them: the machine's description (CPU,
// cores, memory, core pinning, heap policy; the GL renderer is added by the harness) and its
// key, a run's random key, and the time in UTC.
#include <sched.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <thread>

#include "frameplan/measure/heap.h"
#include "frameplan/measure/perf_db.h"

namespace frameplan::measure {
namespace {

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string read_first_match(const char* file, const std::string& prefix) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon == std::string::npos) return "";
      std::size_t start = line.find_first_not_of(" \t", colon + 1);
      return start == std::string::npos ? "" : line.substr(start);
    }
  }
  return "";
}

std::string affinity_list() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return "";
  std::string out;
  int run_start = -1;
  auto flush = [&](int end) {
    if (run_start < 0) return;
    if (!out.empty()) out += ',';
    out += std::to_string(run_start);
    if (end > run_start) out += "-" + std::to_string(end);
    run_start = -1;
  };
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) {
      if (run_start < 0) run_start = cpu;
    } else {
      flush(cpu - 1);
    }
  }
  flush(CPU_SETSIZE - 1);
  return out;
}

}  // namespace

std::string MachineInfo::key() const {
  const std::string joined = cpu_model + '\x1f' + std::to_string(cores) + '\x1f' +
                             std::to_string(memory_bytes) + '\x1f' + renderer + '\x1f' +
                             mesa_version + '\x1f' + lp_num_threads + '\x1f' + core_pinning +
                             (heap.empty() ? "" : '\x1f' + heap);
  return hex64(fnv1a(joined));
}

std::string mesa_version_of(const std::string& gl_version) {
  const std::size_t at = gl_version.find("Mesa ");
  if (at == std::string::npos) return "";
  const std::size_t end = gl_version.find_first_of(" )", at + 5);
  return gl_version.substr(at + 5, end == std::string::npos ? std::string::npos : end - at - 5);
}

MachineInfo probe_machine() {
  MachineInfo m;
  m.cpu_model = read_first_match("/proc/cpuinfo", "model name");
  if (m.cpu_model.empty()) m.cpu_model = "unknown";
  m.cores = static_cast<int>(std::thread::hardware_concurrency());
  const std::string mem = read_first_match("/proc/meminfo", "MemTotal");  // "24570000 kB"
  m.memory_bytes = mem.empty() ? 0 : std::stoll(mem) * 1024;
  if (const char* lp = std::getenv("LP_NUM_THREADS")) m.lp_num_threads = lp;
  m.core_pinning = affinity_list();
  m.heap = heap_policy();
  return m;
}

std::string new_run_key() {
  std::random_device rd;
  const std::uint64_t hi = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  const std::uint64_t lo = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return hex64(hi) + hex64(lo);
}

std::string utc_now_iso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace frameplan::measure
