// A sweep killed with SIGKILL at random moments resumes with no configuration lost and
// none recorded twice (docs/design.md decision 5: one transaction per configuration).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>

namespace {

namespace fs = std::filesystem;

// Runs frameplan with args, stdout and stderr to /dev/null; kills it with SIGKILL after
// `kill_after_ms` (< 0: let it finish). Returns the exit status, or -9 when killed.
int run_frameplan(const std::vector<std::string>& args, int kill_after_ms) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string bin = FRAMEPLAN_BIN;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  if (kill_after_ms >= 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(kill_after_ms));
    kill(pid, SIGKILL);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) return -WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(BenchResume, KilledSweepResumesWithNothingLostOrTwice) {
  const fs::path dir = fs::temp_directory_path() / ("frameplan_resume_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string sweep = (dir / "sweep.json").string();
  const std::string db = (dir / "perf.sqlite").string();
  // 2 variants x 4 light counts x 2 meshes = 16 small configurations.
  std::ofstream(sweep) << R"({"name": "resume",
    "axes": {"variant": ["frame.base", "shadows.none"], "lights": [1, 2, 3, 4],
             "mesh": ["car", "tiger"], "resolution": [[96, 54]]},
    "repetition": {"warmup_frames": 1, "min_frames": 6, "max_frames": 12}})";
  const std::vector<std::string> args = {"bench", "--sweep", sweep, "--db", db, "--resume"};

  // Kill runs early (5-150 ms: each finishes at most a few configurations) until four were
  // killed mid-sweep or one finished by itself; then let one run to the end.
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> delay(5, 150);
  int killed = 0;
  std::string statuses;
  for (int attempt = 0; attempt < 30 && killed < 4; ++attempt) {
    const int status = run_frameplan(args, delay(rng));
    statuses += std::to_string(status) + " ";
    if (status == -SIGKILL) {
      ++killed;
    } else {
      ASSERT_EQ(status, 0) << "statuses so far: " << statuses;
      break;  // the sweep completed before the kill
    }
  }
  ASSERT_EQ(run_frameplan(args, -1), 0);

  // Every key once: export the summaries and count frame_ms rows per key.
  const std::string csv = (dir / "perf.csv").string();
  ASSERT_EQ(run_frameplan({"db", "export", db, "--csv", csv}, -1), 0);
  std::istringstream lines(read_all(csv));
  std::string line;
  std::getline(lines, line);  // header
  std::multiset<std::string> keys;
  while (std::getline(lines, line)) {
    if (line.find(",frame_ms,") == std::string::npos) continue;
    const std::size_t start = line.find("sweep=resume;");
    ASSERT_NE(start, std::string::npos) << line;
    keys.insert(line.substr(start, line.find(',', start) - start));
  }
  std::set<std::string> unique(keys.begin(), keys.end());
  EXPECT_EQ(unique.size(), 16u) << "configurations lost";
  EXPECT_EQ(keys.size(), 16u) << "configurations recorded twice";
  // The test means something only if some runs were killed mid-sweep.
  EXPECT_GE(killed, 3) << "statuses: " << statuses;
  fs::remove_all(dir);
}

}  // namespace
