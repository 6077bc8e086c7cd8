#include "frameplan/fuzzy/errors.h"

namespace frameplan::fuzzy {
namespace {

std::string format(const std::string& file, SourceLocation location,
                   const std::string& message) {
  std::string out;
  if (!file.empty()) out += file + ":";
  if (location.line > 0) {
    out += std::to_string(location.line) + ":";
    if (location.column > 0) out += std::to_string(location.column) + ":";
  }
  if (!out.empty()) out += " ";
  return out + message;
}

}  // namespace

InputError::InputError(std::string file, SourceLocation location, const std::string& message)
    : std::invalid_argument(format(file, location, message)),
      file_(std::move(file)),
      location_(location),
      message_(message) {}

}  // namespace frameplan::fuzzy
