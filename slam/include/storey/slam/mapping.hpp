// The SLAM stage end to end: a recording in, the multi-level map out.
#pragma once

#include <functional>
#include <optional>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/slam/level_maps.hpp"
#include "storey/slam/slam_2d.hpp"

namespace storey::slam {

struct MappingOptions {
  Slam2dOptions slam;
  double map_resolution = 0.05;  // m per cell of the written maps
};

struct MappingReport {
  SlamStatistics slam;
  double wall_seconds = 0.0;
  double data_seconds = 0.0;  // from the first scan to the last
};

// `progress(fraction)` is called as scans are mapped. Warnings (scans with no usable reading,
// timestamps going backwards) go to diagnostics; nullopt with an error when nothing can be
// mapped.
std::optional<MultiLevelMap> map_recording(const Dataset& recording, const MappingOptions& options,
                                           DiagnosticList& diagnostics, MappingReport* report,
                                           const std::function<void(double)>& progress = {});

}  // namespace storey::slam
