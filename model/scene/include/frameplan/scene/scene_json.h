// Reading and writing scene specs as JSON (the keys of docs/design.md).
//
// Reading checks everything a later stage would trip over and throws SpecError, whose
// message names the source (file name), the JSON path (e.g. `lights.dynamic`) and what
// was expected. Nothing is returned half-read. Writing emits every key, defaults
// included, so what is written reads back to an equal spec.
#pragma once

#include <stdexcept>
#include <string>

#include "frameplan/scene/scene_spec.h"

namespace frameplan::scene {

class SpecError : public std::invalid_argument {
 public:
  SpecError(std::string source, std::string json_path, std::string expected);
  const std::string& source() const { return source_; }
  const std::string& json_path() const { return json_path_; }  // "" for the whole document
  const std::string& expected() const { return expected_; }

 private:
  std::string source_;
  std::string json_path_;
  std::string expected_;
};

// Parses JSON text. `source` names it in errors (a file name, or "<stdin>").
// `base_dir` resolves a relative OBJ mesh path; empty means the current folder.
SceneSpec parse_scene(const std::string& text, const std::string& source,
                      const std::string& base_dir = "");

// Reads a file; a file that cannot be opened is a SpecError too.
SceneSpec load_scene_file(const std::string& path);

// Pretty-printed JSON with every key.
std::string to_json_text(const SceneSpec& spec);

}  // namespace frameplan::scene
