// Every setting of the SLAM stage in one YAML file, read in one place and printed back with its
// defaults and what each means (storey map --print-config).
#pragma once

#include <filesystem>
#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/slam/mapping.hpp"

namespace storey::slam {

// Reads the settings a file names over `options` (unknown names, wrong types and values out of
// range are errors with their line and column).
bool read_mapping_options(const std::filesystem::path& path, MappingOptions* options,
                          DiagnosticList& diagnostics);
// The YAML text of `options`, a comment per setting (unit, meaning); read_mapping_options reads
// it back to the same values.
std::string format_mapping_options(const MappingOptions& options);
// The 2D SLAM settings alone (the benches' logs have one level); the other sections are read
// and left.
bool read_slam_options(const std::filesystem::path& path, Slam2dOptions* options,
                       DiagnosticList& diagnostics);

}  // namespace storey::slam
