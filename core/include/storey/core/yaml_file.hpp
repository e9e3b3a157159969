// Loading a YAML file with errors as diagnostics: every reader of a YAML file (calibration,
// manifests, maps, the simulator's and SLAM's settings, level maps) shares it. Include it only
// where yaml-cpp is linked.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/core/file_io.hpp"

namespace storey::detail {

// The root node of YAML text; nullopt with "source:line:col: error: ..." when it is not valid
// YAML.
inline std::optional<YAML::Node> parse_yaml(const std::string& text, const std::string& source,
                                            DiagnosticList& diagnostics) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    diagnostics.error({source, static_cast<std::uint32_t>(e.mark.line + 1),
                       static_cast<std::uint32_t>(e.mark.column + 1)},
                      e.msg);
  }
  return std::nullopt;
}

// The file's root node; nullopt with "path: error: <missing>" when it does not exist, the reason
// when it cannot be read (only regular files are: a FIFO would never end), or
// "path:line:col: error: ..." when it is not valid YAML.
inline std::optional<YAML::Node> load_yaml(const std::filesystem::path& path,
                                           DiagnosticList& diagnostics,
                                           const std::string& missing) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    diagnostics.error({path.string(), 0, 0}, missing);
    return std::nullopt;
  }
  std::string why;
  const std::optional<std::string> text = read_file(path, &why);
  if (!text) {
    diagnostics.error({path.string(), 0, 0}, why);
    return std::nullopt;
  }
  return parse_yaml(*text, path.string(), diagnostics);
}

// Where a node is, for a diagnostic: its line and column, or the whole file for a node that is
// not in the file (a missing key).
inline SourceLocation yaml_location(const std::string& path, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (!node.IsDefined() || mark.line < 0) return {path, 0, 0};
  return {path, static_cast<std::uint32_t>(mark.line + 1),
          static_cast<std::uint32_t>(mark.column + 1)};
}

// A number as a settings file prints it: at most 6 decimals, no trailing zeros, never "-0".
inline std::string yaml_number(double v) {
  std::string s = fmt::format("{:.6f}", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

}  // namespace storey::detail
