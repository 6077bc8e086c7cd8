#include "llvmpipe_env.h"

#include <cstdlib>
#include <ostream>
#include <string>

#include "frameplan/measure/perf_db.h"
#include "frameplan/model/models_file.h"

namespace frameplan::cli {

void match_models_llvmpipe_threads(const model::ModelsFile& models, std::ostream& log) {
  const char* here = std::getenv("LP_NUM_THREADS");
  const std::string theirs = models.lp_num_threads;
  if (here == nullptr && !theirs.empty()) {
    setenv("LP_NUM_THREADS", theirs.c_str(), 1);
    log << "real runs: LP_NUM_THREADS=" << theirs << ", as the models' rows were measured\n";
  } else if (here != nullptr && theirs != here) {
    log << "real runs: LP_NUM_THREADS=" << here << " here, the models' rows were measured with "
        << (theirs.empty() ? "it unset" : "LP_NUM_THREADS=" + theirs)
        << ": real and model frame times come from different set-ups\n";
  }
  const std::string cpus = measure::probe_machine().core_pinning;
  if (!models.core_pinning.empty() && models.core_pinning != cpus) {
    log << "real runs: this process may use CPUs " << cpus << ", the models' rows were measured on "
        << models.core_pinning << "\n";
  }
}

void note_models_machine(const model::ModelsFile& models, std::ostream& log) {
  for (const std::string& d : model::machine_differences(models, measure::probe_machine())) {
    log << "note: " << d << "\n";
  }
}

}  // namespace frameplan::cli
