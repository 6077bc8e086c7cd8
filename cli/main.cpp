// frameplan: the command-line entry point. Subcommands register themselves (command.h);
// this file parses, runs the chosen one and maps errors to exit statuses.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include "command.h"
#include "frameplan_version.h"

namespace {

// The OpenMP runtime (CPU physics and particles) reads OMP_WAIT_POLICY once, when it
// loads, and its default spin-waiting keeps idle threads busy on cores that other work
// needs: when other work shares a few cores, a large physics step then takes several times
// as long as with the passive policy. When the user has not chosen, run again with the
// passive policy; an explicit choice is kept.
void prefer_passive_openmp_wait(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  if (setenv("OMP_WAIT_POLICY", "passive", 0) != 0) return;
  execv("/proc/self/exe", argv);
  // exec failed: carry on with the default policy.
}

}  // namespace

int main(int argc, char** argv) {
  prefer_passive_openmp_wait(argv);
  using namespace frameplan::cli;
  CLI::App app{
      "frameplan: model and validate how a real-time renderer trades quality for speed.\n"
      "Subcommands each have --help. Exit status: 0 ok, 1 the work failed, 2 bad input."};
  app.set_version_flag("--version", std::string("frameplan ") + FRAMEPLAN_VERSION + " (git " +
                                        FRAMEPLAN_GIT_REVISION + ")");
  app.require_subcommand(1);

  Action action;
  add_scene_command(app, action);
  add_db_command(app, action);
  add_fuzzy_command(app, action);
  add_select_command(app, action);
  add_model_commands(app, action);
  add_validate_command(app, action);
  add_tune_command(app, action);
  add_run_command(app, action);
  add_accuracy_command(app, action);
  add_report_command(app, action);
  {
    std::string command_line;
    for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
    add_bench_command(app, action, command_line);
    add_calibrate_command(app, action, command_line);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive here as "errors" with exit code 0.
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  if (!action) return kExitOk;
  // FRAMEPLAN_PARSE_ONLY=1: the command line is checked (subcommand, flags, choices, files
  // that must exist) and nothing runs; the documentation's commands are tested this way.
  if (const char* only = std::getenv("FRAMEPLAN_PARSE_ONLY"); only != nullptr && std::string(only) == "1") {
    return kExitOk;
  }
  try {
    return action();
  } catch (const std::invalid_argument& e) {
    std::cerr << "frameplan: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "frameplan: error: " << e.what() << "\n";
    return kExitFailed;
  }
}
