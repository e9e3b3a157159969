// The extraction's settings in a YAML file (storey extract --config FILE), and printed back
// with every default and unit (storey extract --print-config).
#pragma once

#include <filesystem>
#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/semantics/building.hpp"

namespace storey::semantics {

bool read_extraction_options(const std::filesystem::path& path, ExtractionOptions* options,
                             DiagnosticList& diagnostics);
std::string format_extraction_options(const ExtractionOptions& options);

}  // namespace storey::semantics
