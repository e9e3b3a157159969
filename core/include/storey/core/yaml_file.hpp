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

namespace storey::detail {

// The file's root node; nullopt with "path: error: <missing>" when it cannot be opened, or
// "path:line:col: error: ..." when it is not valid YAML.
inline std::optional<YAML::Node> load_yaml(const std::filesystem::path& path,
                                           DiagnosticList& diagnostics,
                                           const std::string& missing) {
  try {
    return YAML::LoadFile(path.string());
  } catch (const YAML::BadFile&) {
    diagnostics.error({path.string(), 0, 0}, missing);
  } catch (const YAML::Exception& e) {
    diagnostics.error({path.string(), static_cast<std::uint32_t>(e.mark.line + 1),
                       static_cast<std::uint32_t>(e.mark.column + 1)},
                      e.msg);
  }
  return std::nullopt;
}

// A number as a settings file prints it: at most 6 decimals, no trailing zeros, never "-0".
inline std::string yaml_number(double v) {
  std::string s = fmt::format("{:.6f}", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

}  // namespace storey::detail
