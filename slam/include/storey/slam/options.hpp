// Every setting of the SLAM stage in one YAML file, read in one place and printed back with its
// defaults and what each means (storey map --print-config).
#pragma once

#include <filesystem>
#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/slam/slam_2d.hpp"

namespace storey::slam {

// Reads the settings a file names over `options` (unknown names, wrong types and values out of
// range are errors with their line and column).
bool read_slam_options(const std::filesystem::path& path, Slam2dOptions* options,
                       DiagnosticList& diagnostics);
// The YAML text of `options`, a comment per setting (unit, meaning); read_slam_options reads it
// back to the same values.
std::string format_slam_options(const Slam2dOptions& options);

}  // namespace storey::slam
