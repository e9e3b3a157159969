// The options of `storey compile`, read from YAML (--config) in this one place and printed back
// (--print-config) in the same form.
#pragma once

#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

namespace storey::cli {

struct CompileConfig {
  script::LoadOptions load;
  script::CompileOptions compile;
};

// Reads the keys present in the file over `config`; problems are diagnostics with line and
// column (unknown keys, wrong types, values out of range).
bool read_config(const std::string& path, CompileConfig* config, DiagnosticList& diagnostics);

// The effective options as YAML that read_config accepts.
std::string print_config(const CompileConfig& config);

}  // namespace storey::cli
