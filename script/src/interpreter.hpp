// Runs a scene file (see interpreter.cpp); validation of the finished scene is in validate.cpp.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <unordered_set>

#include "storey/script/scene.hpp"

namespace storey::script::detail {

struct InterpretInfo {
  SourceLocation start_location;             // of `navigate start`
  std::unordered_set<std::string> poisoned;  // ids whose statements already had errors
};

// The scene as far as the script could be run; diagnostics says whether it is complete.
std::optional<Scene> interpret(std::string_view source, const std::string& path,
                               const LoadOptions& options, DiagnosticList& diagnostics,
                               InterpretInfo* info);

// Checks a run scene as a whole and fills in derived parameters (defaults that depend on other
// elements, stair counts and rises, ramp lengths). Errors point at the parameter that is wrong.
void validate(Scene& scene, const InterpretInfo& info, const Limits& limits,
              DiagnosticList& diagnostics);

}  // namespace storey::script::detail
