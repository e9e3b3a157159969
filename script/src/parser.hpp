// The parser: tokens to a syntax tree. A syntax error skips the rest of its line, so that one
// mistake gives one diagnostic and the following lines are still checked.
#pragma once

#include <string>
#include <string_view>

#include "ast.hpp"
#include "storey/core/diagnostic.hpp"

namespace storey::script::detail {

File parse(std::string_view source, const std::string& path, DiagnosticList& diagnostics);

}  // namespace storey::script::detail
