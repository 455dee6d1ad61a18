#pragma once
// Checks every pointguard YAML reader shares.
//
// YAML merge keys (`<<: *defaults`, YAML 1.1) are not resolved by yaml-cpp 0.7: a loader saw
// a field named "<<" and the merged fields were missing, or ignored without a word. Every
// pointguard YAML reader refuses them with this message instead.
#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace pointguard::calibration {

// A scalar as quoted in a message: its first line, at most 40 characters (a file that is not
// YAML at all, such as /etc/passwd, is one scalar and was quoted whole).
inline std::string QuoteYamlScalar(const std::string& text) {
  constexpr std::size_t kMax = 40;
  const std::size_t line_end = text.find('\n');
  if (line_end == std::string::npos && text.size() <= kMax) return "'" + text + "'";
  return "'" + text.substr(0, std::min({line_end, kMax})) + "...' (" + std::to_string(text.size()) + " characters)";
}

// Throws std::runtime_error "<source>:<line>: '<<' ..." at the first merge key in `node`.
// Aliases are walked again wherever they are used, so the walk is bounded: it is a
// diagnostic, the loaders' own checks still apply to what it does not reach.
inline void RejectYamlMergeKeys(const YAML::Node& node, const std::string& source, int depth = 0) {
  static thread_local std::size_t budget = 0;
  if (depth == 0) budget = 100000;
  if (depth > 64 || budget == 0 || !node.IsDefined()) return;
  --budget;
  if (node.IsMap()) {
    for (const auto& entry : node) {
      // A quoted "<<" (tag "!") is an ordinary key.
      if (entry.first.IsScalar() && entry.first.Scalar() == "<<" && entry.first.Tag() != "!") {
        throw std::runtime_error(source + ":" + std::to_string(entry.first.Mark().line + 1) +
                                 ": '<<' (a YAML merge key) is not supported (yaml-cpp 0.7 does not resolve it): "
                                 "write the merged fields out in this map");
      }
      RejectYamlMergeKeys(entry.second, source, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) RejectYamlMergeKeys(item, source, depth + 1);
  }
}

}  // namespace pointguard::calibration
