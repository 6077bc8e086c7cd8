// The models file a command reads when --models is not given: one fitted on this machine.
//
// Looked for, in order: the user's models folder (user_models_dir: where a user keeps
// the models they fit with `frameplan fit --out` on their own measurements), then the
// shipped data/models/. A file qualifies when its rows were measured on this machine's CPU
// model and core count. Among those, first one whose rows ran with this process's
// LP_NUM_THREADS, then the user's before the shipped, then the newest. The GL renderer is
// not compared: finding it takes a GL context, and every shipped file is llvmpipe's. When
// none qualifies: data/models/default.json, and the message says why.
#pragma once

#include <iosfwd>
#include <string>

namespace frameplan::cli {

// $FRAMEPLAN_MODELS_DIR, else $XDG_DATA_HOME/frameplan/models, else
// ~/.local/share/frameplan/models ("" when none can be formed).
std::string user_models_dir();

struct ModelsChoice {
  std::string path;
  std::string why;  // one line: "fitted on this machine's CPU (...)" or why the default
};

ModelsChoice choose_models_file();

// The description of this machine ("CPU, N cores") when `rows_machine` (a description
// that starts with the rows' CPU and core count) is another one's; "" when it is this one's
// or says nothing.
std::string this_machine_unless(const std::string& rows_machine);

// `given` when not empty, else choose_models_file(), saying on `log` which file and why.
std::string models_file_or_default(const std::string& given, std::ostream& log);

}  // namespace frameplan::cli
