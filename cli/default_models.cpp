#include "default_models.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/models_file.h"

namespace frameplan::cli {

std::string user_models_dir() {
  if (const char* d = std::getenv("FRAMEPLAN_MODELS_DIR"); d != nullptr && *d != '\0') return d;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x != nullptr && *x != '\0') {
    return std::string(x) + "/frameplan/models";
  }
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') {
    return std::string(h) + "/.local/share/frameplan/models";
  }
  return "";
}

namespace {

struct Candidate {
  std::string path;
  bool user = false;
  bool same_threads = false;
  std::string created_at;
  std::string machine;
};

void collect(const std::string& dir, bool user, const measure::MachineInfo& here, std::vector<Candidate>& out) {
  std::error_code ec;
  if (dir.empty() || !std::filesystem::is_directory(dir, ec)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    // default.json is a link to one of the shipped files, not a machine of its own.
    if (entry.path().extension() != ".json" || entry.is_symlink()) continue;
    try {
      const model::ModelsFile m = model::read_models_file(entry.path().string());
      if (m.cpu_model.empty() || m.cpu_model != here.cpu_model || m.cores != here.cores) continue;
      out.push_back({entry.path().string(), user, m.lp_num_threads == here.lp_num_threads, m.created_at,
                     m.machine});
    } catch (const std::invalid_argument&) {
      // Not a models file this build reads: not a candidate.
    }
  }
}

}  // namespace

ModelsChoice choose_models_file() {
  const measure::MachineInfo here = measure::probe_machine();
  std::vector<Candidate> found;
  const std::string user = user_models_dir();
  collect(user, true, here, found);
  collect(FRAMEPLAN_DATA_DIR "/models", false, here, found);
  const std::string cpu = "\"" + here.cpu_model + "\", " + std::to_string(here.cores) + " cores";
  if (found.empty()) {
    return {FRAMEPLAN_DATA_DIR "/models/default.json",
            "the shipped default: no models file in " + (user.empty() ? std::string() : user + " or ") +
                FRAMEPLAN_DATA_DIR "/models was fitted on this machine's CPU (" + cpu +
                "); `frameplan bench` and `frameplan fit --out " +
                (user.empty() ? std::string("FILE") : user + "/<name>.json") + "` make one"};
  }
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.same_threads, a.user, a.created_at) > std::tie(b.same_threads, b.user, b.created_at);
  });
  const Candidate& c = found.front();
  std::string why = "fitted on this machine's CPU (" + cpu + ")";
  if (c.user) why += ", from the user's models folder";
  if (found.size() > 1) why += "; one of " + std::to_string(found.size()) + " that were";
  return {c.path, why};
}

std::string this_machine_unless(const std::string& rows_machine) {
  if (rows_machine.empty() || rows_machine == "this machine") return "";
  const measure::MachineInfo here = measure::probe_machine();
  const std::string me = here.cpu_model + ", " + std::to_string(here.cores) + " cores";
  return rows_machine.rfind(me, 0) == 0 ? "" : me;
}

std::string models_file_or_default(const std::string& given, std::ostream& log) {
  if (!given.empty()) return given;
  const ModelsChoice c = choose_models_file();
  log << "models: " << c.path << " (" << c.why << "; --models to choose another)\n";
  return c.path;
}

}  // namespace frameplan::cli
