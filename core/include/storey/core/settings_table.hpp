// A settings file as a table: each key names a section, a setting, its unit factor, its range
// and the field it sets (storey map's and storey extract's settings; the simulator's, with
// other rules for signs and rates, still read their own way). Reading reports a wrong name or value
// at its line and column; printing writes every setting with its comment (--print-config). Include
// it only where yaml-cpp is linked.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/core/yaml_file.hpp"

namespace storey::detail {

// Where a setting lives: a number, a whole number, a flag or a name (one of the key's choices).
struct SettingRef {
  double* real = nullptr;
  int* whole = nullptr;
  bool* flag = nullptr;
  std::string* name = nullptr;
};

template <typename Options>
struct SettingKey {
  const char* section;
  const char* name;
  double factor;    // file value x factor = the value in the code (deg -> rad)
  double min, max;  // in file units
  std::function<SettingRef(Options&)> field;
  const char* comment;
  const std::vector<std::string>* choices = nullptr;  // the names a name setting takes
};

inline constexpr double kNoLimit = std::numeric_limits<double>::infinity();
// As a minimum: the value must be above 0 (a rate).
inline constexpr double kPositive = std::numeric_limits<double>::min();

// Reads the settings a file names into *options (the others keep their values).
template <typename Options>
bool read_settings(const std::filesystem::path& path, const std::vector<SettingKey<Options>>& keys,
                   Options* options, DiagnosticList& diagnostics) {
  const std::string file = path.string();
  const std::optional<YAML::Node> loaded =
      load_yaml(path, diagnostics, "cannot open: No such file or directory");
  if (!loaded) return false;
  const auto where = [&](const YAML::Node& n) {
    return SourceLocation{file, static_cast<std::uint32_t>(n.Mark().line + 1),
                          static_cast<std::uint32_t>(n.Mark().column + 1)};
  };
  if (loaded->IsNull()) return true;
  if (!loaded->IsMap()) {
    std::string sections;
    for (const SettingKey<Options>& k : keys)
      if (sections.find(k.section) == std::string::npos)
        sections += (sections.empty() ? "" : ", ") + std::string(k.section);
    diagnostics.error({file, 1, 1}, "expected the sections " + sections);
    return false;
  }
  bool ok = true;
  for (const auto& section : *loaded) {
    const std::string name = section.first.Scalar();
    if (!section.second.IsMap()) {
      diagnostics.error(where(section.first), fmt::format("'{}' must be a section", name));
      ok = false;
      continue;
    }
    for (const auto& entry : section.second) {
      const std::string key = entry.first.Scalar();
      const SettingKey<Options>* found = nullptr;
      for (const SettingKey<Options>& k : keys)
        if (name == k.section && key == k.name) found = &k;
      if (found == nullptr) {
        diagnostics.error(where(entry.first), fmt::format("unknown setting '{}.{}'", name, key));
        ok = false;
        continue;
      }
      const SettingRef ref = found->field(*options);
      if (ref.name != nullptr) {
        std::string value;
        try {
          value = entry.second.as<std::string>();
        } catch (const YAML::Exception&) {
        }
        std::string choices;
        for (const std::string& c : *found->choices) choices += (choices.empty() ? "" : ", ") + c;
        if (std::find(found->choices->begin(), found->choices->end(), value) ==
            found->choices->end()) {
          diagnostics.error(where(entry.second),
                            fmt::format("'{}.{}' must be one of {}", name, key, choices));
          ok = false;
          continue;
        }
        *ref.name = value;
        continue;
      }
      if (ref.flag != nullptr) {
        try {
          *ref.flag = entry.second.as<bool>();
        } catch (const YAML::Exception&) {
          diagnostics.error(where(entry.second),
                            fmt::format("'{}.{}' must be true or false", name, key));
          ok = false;
        }
        continue;
      }
      double v = 0.0;
      bool number = true;
      try {
        v = entry.second.as<double>();
      } catch (const YAML::Exception&) {
        number = false;
      }
      const bool whole = ref.whole != nullptr;
      if (!number || !std::isfinite(v) || v < found->min || v > found->max ||
          (whole && v != std::floor(v))) {
        const std::string range =
            found->min == -kNoLimit && found->max == kNoLimit   ? ""
            : found->min == kPositive && found->max == kNoLimit ? " above 0"
            : found->max == kNoLimit
                ? fmt::format(" at least {}", yaml_number(found->min))
                : fmt::format(" in {} .. {}", yaml_number(found->min), yaml_number(found->max));
        diagnostics.error(where(entry.second),
                          fmt::format("'{}.{}' must be {}{}", name, key,
                                      whole ? "a whole number" : "a number", range));
        ok = false;
        continue;
      }
      if (whole)
        *ref.whole = static_cast<int>(v);
      else
        *ref.real = v * found->factor;
    }
  }
  return ok;
}

// Every setting with its value and comment, section by section, under `header` (a comment).
template <typename Options>
std::string format_settings(const std::vector<SettingKey<Options>>& keys, Options options,
                            const std::string& header) {
  std::string out = header, section;
  for (const SettingKey<Options>& k : keys) {
    if (section != k.section) {
      section = k.section;
      out += section + ":\n";
    }
    const SettingRef ref = k.field(options);
    if (ref.name != nullptr)
      out += fmt::format("  {}: {}", k.name, *ref.name);
    else if (ref.flag != nullptr)
      out += fmt::format("  {}: {}", k.name, *ref.flag ? "true" : "false");
    else
      out += fmt::format("  {}: {}", k.name,
                         yaml_number(ref.whole != nullptr ? *ref.whole : *ref.real / k.factor));
    if (*k.comment) out += fmt::format("  # {}", k.comment);
    out += "\n";
  }
  return out;
}

}  // namespace storey::detail
