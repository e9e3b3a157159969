// A 2D trajectory: stamped planar poses, as SLAM writes them (MAPS/trajectory.txt) and as the
// evaluation reads them ("timestamp x y theta" lines).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"

namespace storey {

struct TimedPose {
  double timestamp = 0.0;
  Pose2 pose;
};

// Lines "timestamp x y theta" (s, m, rad), '#' comments; more columns are ignored.
bool read_trajectory_2d(const std::filesystem::path& path, std::vector<TimedPose>* trajectory,
                        DiagnosticList& diagnostics);
std::string format_trajectory_2d(const std::vector<TimedPose>& trajectory);

}  // namespace storey
