#include "llvmpipe_env.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "frameplan/measure/heap.h"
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

void match_models_heap(const model::ModelsFile& models, std::ostream& log) {
  if (models.heap != measure::kHeapResident) return;  // glibc's default, as this process has
  apply_heap_option(models.heap);
  if (measure::heap_policy() == measure::kHeapResident) {
    log << "real runs: the heap kept resident, as the models' rows were measured\n";
  }
}

void add_heap_option(CLI::App& command, std::string& heap) {
  command
      .add_option("--heap", heap,
                  "What the C library does with memory the renderer frees (recorded with the "
                  "rows): resident keeps it mapped; trim, glibc's default, gives it back and "
                  "faults it in again every frame (measure/heap.h)")
      ->check(CLI::IsMember({std::string(measure::kHeapResident), std::string("trim")}))
      ->capture_default_str();
}

void apply_heap_option(const std::string& heap) {
  if (heap != measure::kHeapResident || measure::keep_heap_resident()) return;
  if (!measure::kHeapCanBeKept) {
    // A sanitizer build: its allocator is not glibc's. The rows say so (heap "").
    std::cerr << "note: --heap resident: this build's allocator (AddressSanitizer's) has no "
                 "heap to keep; the rows record the C library's default\n";
    return;
  }
  throw std::runtime_error("--heap resident: the C library refused (mallopt)");
}

void note_models_machine(const model::ModelsFile& models, std::ostream& log) {
  const measure::MachineInfo here = measure::probe_machine();
  const std::vector<std::string> differences = model::machine_differences(models, here);
  for (const std::string& d : differences) log << "note: " << d << "\n";
  if (differences.empty()) return;
  // A shipped models file fitted on this CPU, if there is one.
  std::error_code ec;
  for (const auto& entry :
       std::filesystem::directory_iterator(FRAMEPLAN_DATA_DIR "/models", ec)) {
    if (entry.path().extension() != ".json" || entry.is_symlink()) continue;
    try {
      const model::ModelsFile other = model::read_models_file(entry.path().string());
      if (other.machine_key != models.machine_key && !other.cpu_model.empty() &&
          model::machine_differences(other, here).empty()) {
        log << "note: " << entry.path().string() << " was fitted on this CPU (--models "
            << entry.path().string() << ")\n";
      }
    } catch (const std::invalid_argument&) {
      // Not a models file this build reads: not offered.
    }
  }
}

}  // namespace frameplan::cli
