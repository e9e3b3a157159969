// The checker: static checks of each top-level statement against the schema, before it runs —
// unknown statements' kinds, unknown or repeated parameters, missing required ones, unknown
// functions. Statements it rejects are not run.
#pragma once

#include <string>
#include <unordered_set>

#include "ast.hpp"
#include "storey/core/diagnostic.hpp"

namespace storey::script::detail {

struct CheckResult {
  // Statements that cannot run at all (an unknown element kind).
  std::unordered_set<const Statement*> rejected;
  // Statements that run but whose element is incomplete (a required parameter is missing): its
  // id is known, so later statements naming it report nothing more, but it is never built.
  std::unordered_set<const Statement*> incomplete;
  // Parameters to ignore when the statement runs (unknown names, repeated ones).
  std::unordered_set<const Param*> ignored;
};

// One top-level statement (with the body of a loop) of the file at `path`.
CheckResult check(const Statement& statement, const std::string& path, DiagnosticList& diagnostics);

// The language's functions: name and number of arguments (-1: one or more).
int function_arity(const std::string& name);
const std::vector<std::string>& function_names();

}  // namespace storey::script::detail
