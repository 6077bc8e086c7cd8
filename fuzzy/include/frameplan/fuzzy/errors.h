// Bad input to the fuzzy module: an FCL file, a knowledge base built in code, a table of
// facts. Every such error is an InputError, derived from std::invalid_argument as the CLI
// contract asks (cli/command.h): what() reads "FILE:LINE:COLUMN: message", with the parts
// that are unknown left out, so a user can jump to the place.
#pragma once

#include <stdexcept>
#include <string>

namespace frameplan::fuzzy {

// Where something was read from. line and column count from 1; 0 means unknown (a
// knowledge base built in code has no locations).
struct SourceLocation {
  int line = 0;
  int column = 0;
};

class InputError : public std::invalid_argument {
 public:
  InputError(std::string file, SourceLocation location, const std::string& message);

  const std::string& file() const { return file_; }
  int line() const { return location_.line; }
  int column() const { return location_.column; }
  // The message without the "FILE:LINE:COLUMN: " prefix.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  SourceLocation location_;
  std::string message_;
};

}  // namespace frameplan::fuzzy
