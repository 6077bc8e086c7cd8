// Internal: small text helpers the knowledge-base readers share.
#pragma once

#include <cctype>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace frameplan::fuzzy::internal {

inline std::string_view trim(std::string_view v) {
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.front()))) v.remove_prefix(1);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.remove_suffix(1);
  return v;
}

inline std::vector<std::string> words_of(std::string_view v) {
  std::istringstream in{std::string(v)};
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Calls f(line_number, line) for each line of `text` (from 1; a trailing '\r' dropped).
template <typename F>
void for_each_line(std::string_view text, F&& f) {
  std::size_t pos = 0;
  int line = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view raw = text.substr(pos, end - pos);
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
    f(++line, raw);
    pos = end + 1;
  }
}

}  // namespace frameplan::fuzzy::internal
