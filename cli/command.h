// The pieces every subcommand file shares.
//
// Each subcommand lives in its own file (cli/<name>_command.cpp) and exposes one
// `add_<name>_command(CLI::App&, Action&)` that registers its CLI11 subcommand and, when
// the user picks it, stores the work to run in `action`. main() parses, then runs it.
//
// Exit status (docs/design.md, the CLI contract): 0 ok, 1 the work failed, 2 bad input or
// usage. A module reports bad input by throwing an exception derived from
// std::invalid_argument whose what() names the file, the line or JSON path and what was
// expected; main() prints it and exits 2. Any other std::exception exits 1.
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace frameplan::cli {

using Action = std::function<int()>;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

void add_scene_command(CLI::App& app, Action& action);
void add_fuzzy_command(CLI::App& app, Action& action);
void add_db_command(CLI::App& app, Action& action);
void add_select_command(CLI::App& app, Action& action);
void add_run_command(CLI::App& app, Action& action);
void add_model_commands(CLI::App& app, Action& action);
void add_validate_command(CLI::App& app, Action& action);
void add_tune_command(CLI::App& app, Action& action);
void add_accuracy_command(CLI::App& app, Action& action);
void add_report_command(CLI::App& app, Action& action);
// `command_line` is recorded with each run in the performance database.
void add_bench_command(CLI::App& app, Action& action, const std::string& command_line);
void add_calibrate_command(CLI::App& app, Action& action, const std::string& command_line);

}  // namespace frameplan::cli
