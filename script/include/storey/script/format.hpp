// `storey fmt`: the canonical layout of a scene script. Comments and single blank lines are
// kept; formatting a formatted script changes nothing.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "storey/core/diagnostic.hpp"

namespace storey::script {

// The formatted text, or std::nullopt when the script has syntax errors (in diagnostics).
std::optional<std::string> format_script(std::string_view source, const std::string& path,
                                         DiagnosticList& diagnostics);

}  // namespace storey::script
