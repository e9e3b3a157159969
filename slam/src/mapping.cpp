#include "storey/slam/mapping.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace storey::slam {

std::optional<MultiLevelMap> map_recording(const Dataset& recording, const MappingOptions& options,
                                           DiagnosticList& diagnostics, MappingReport* report,
                                           const std::function<void(double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  std::string name = recording.name;
  if (name.empty()) name.assign("recording");
  if (recording.laser.empty()) {
    diagnostics.error({name, 0, 0}, "no laser scans to map");
    return std::nullopt;
  }
  // Scans out of time order are mapped in the order recorded, with a warning: the motion
  // between them still comes from odometry.
  std::size_t backwards = 0;
  for (std::size_t i = 1; i < recording.laser.size(); ++i)
    if (recording.laser[i].timestamp < recording.laser[i - 1].timestamp) ++backwards;
  if (backwards > 0)
    diagnostics.warning({name, 0, 0},
                        fmt::format("{} scan(s) have a timestamp earlier than the scan before; "
                                    "mapped in the order recorded",
                                    backwards));
  Slam2d slam(options.slam);
  const std::vector<ScanInput> inputs = scan_inputs(recording);
  MultiLevelMap out;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    slam.add_scan(*inputs[i].scan, inputs[i].odometry, inputs[i].laser_in_robot);
    if (progress) progress(0.95 * static_cast<double>(i + 1) / static_cast<double>(inputs.size()));
  }
  slam.finish();
  const std::vector<Rigid2> poses = slam.trajectory();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    out.trajectory.push_back({inputs[i].scan->timestamp, poses[i].to_pose()});
    out.level_of.push_back(0);
  }
  LevelMap level;
  level.id = "0";
  level.grid = slam.occupancy_grid(options.map_resolution);
  level.scans = poses.size();
  out.levels.push_back(std::move(level));
  if (slam.statistics().empty_scans > 0)
    diagnostics.warning({name, 0, 0},
                        fmt::format("{} scan(s) had no usable reading; their poses follow odometry",
                                    slam.statistics().empty_scans));
  if (progress) progress(1.0);
  if (report) {
    report->slam = slam.statistics();
    report->data_seconds = recording.laser.back().timestamp - recording.laser.front().timestamp;
    report->wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace storey::slam
