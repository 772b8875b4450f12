#pragma once
// JSON lines as our programs write them (grconv-echo's samples, grconv-sim-baxter --record, summaries).
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace grconv::testing {

// One JSON object per line; a last line cut short (a writer still writing, or killed mid-line) is ignored, and
// any other line that is not JSON throws.
inline std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (in.eof() && text.back() != '\n') break;
    lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

// The last line of `text` as JSON: a program's summary, which it prints last (grconv-controller does);
// discarded (is_discarded()) when that line is not JSON.
inline nlohmann::json last_json_line(const std::string& text) {
  const auto nl = text.find_last_of('\n', text.size() >= 2 ? text.size() - 2 : 0);
  return nlohmann::json::parse(text.substr(nl == std::string::npos ? 0 : nl + 1), nullptr, false);
}

}  // namespace grconv::testing
