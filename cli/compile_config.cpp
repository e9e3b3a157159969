// YAML options of `storey compile` (yaml-cpp).
#include "compile_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <functional>
#include <vector>

#include "storey/core/yaml_file.hpp"
#include "storey/script/schema.hpp"

namespace storey::cli {
namespace {

// A limit is at most this: beyond it, it no longer limits anything a machine could hold.
constexpr long long kMaxLimit = 1'000'000'000;

// A limit that the loader honours, with its comment for --print-config.
struct LimitField {
  const char* name;
  std::size_t script::Limits::*field;
  const char* comment;
};
constexpr LimitField kLimitFields[] = {
    {"max_elements", &script::Limits::max_elements, "elements alive at once"},
    {"max_statements", &script::Limits::max_statements, "statements run, loops included"},
    {"max_loop_iterations", &script::Limits::max_loop_iterations, "iterations of one loop"},
    {"max_polygon_points", &script::Limits::max_polygon_points,
     "points of one floor or ceiling polygon"},
    {"max_path_points", &script::Limits::max_path_points,
     "waypoints of a path, poses of a trajectory"},
    {"max_include_depth", &script::Limits::max_include_depth, "files included within one another"},
};

SourceLocation at(const std::string& path, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return {path, 0, 0};
  return {path, static_cast<std::uint32_t>(mark.line + 1),
          static_cast<std::uint32_t>(mark.column + 1)};
}

std::vector<std::string> names(std::initializer_list<const char*> list) {
  return {list.begin(), list.end()};
}

}  // namespace

bool read_config(const std::string& path, CompileConfig* config, DiagnosticList& diagnostics) {
  const std::optional<YAML::Node> loaded = detail::load_yaml(path, diagnostics, "cannot open");
  if (!loaded) return false;
  const YAML::Node root = *loaded;
  if (root.IsNull()) return true;
  if (!root.IsMap()) {
    diagnostics.error(at(path, root), "expected a mapping of options (layout, limits)");
    return false;
  }
  const std::size_t errors = diagnostics.error_count();
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    const YAML::Node& value = entry.second;
    if (key == "layout") {
      const std::string layout = value.IsScalar() ? value.as<std::string>() : "";
      if (layout == "elements") {
        config->compile.layout = script::GltfLayout::kElements;
      } else if (layout == "merged") {
        config->compile.layout = script::GltfLayout::kMerged;
      } else {
        diagnostics.error(at(path, value), "'layout' is elements or merged");
      }
    } else if (key == "limits") {
      if (!value.IsMap()) {
        diagnostics.error(at(path, value), "'limits' is a mapping of limits");
        continue;
      }
      for (const auto& limit : value) {
        const std::string name = limit.first.Scalar();
        const LimitField* field = nullptr;
        std::vector<std::string> known;
        for (const LimitField& f : kLimitFields) {
          known.emplace_back(f.name);
          if (name == f.name) field = &f;
        }
        if (field == nullptr) {
          const std::string m = script::closest_match(name, known);
          diagnostics.error(at(path, limit.first),
                            fmt::format("unknown limit '{}'{}", name,
                                        m.empty() ? "" : fmt::format(" (did you mean '{}'?)", m)));
          continue;
        }
        long long n = -1;
        try {
          n = limit.second.as<long long>();
        } catch (const YAML::Exception&) {
        }
        if (n < 1 || n > kMaxLimit) {
          diagnostics.error(at(path, limit.second),
                            fmt::format("'{}' is a whole number in 1 .. {}", name, kMaxLimit));
          continue;
        }
        config->load.limits.*(field->field) = static_cast<std::size_t>(n);
      }
    } else {
      const std::string m = script::closest_match(key, names({"layout", "limits"}));
      diagnostics.error(at(path, entry.first),
                        fmt::format("unknown option '{}'{}", key,
                                    m.empty() ? "" : fmt::format(" (did you mean '{}'?)", m)));
    }
  }
  return diagnostics.error_count() == errors;
}

std::string print_config(const CompileConfig& config) {
  std::string out = "# storey compile options (storey compile --config FILE)\n";
  out += fmt::format("layout: {}  # elements: a mesh per element; merged: a mesh per level\n",
                     config.compile.layout == script::GltfLayout::kMerged ? "merged" : "elements");
  out += "limits:\n";
  for (const LimitField& f : kLimitFields) {
    out += fmt::format("  {}: {}  # {}\n", f.name, config.load.limits.*(f.field), f.comment);
  }
  return out;
}

}  // namespace storey::cli
