// 2D trajectory files (trajectory.hpp).
#include "storey/core/trajectory.hpp"

#include <fmt/format.h>

#include "storey/core/file_io.hpp"

namespace storey {

bool read_trajectory_2d(const std::filesystem::path& path, std::vector<TimedPose>* trajectory,
                        DiagnosticList& diagnostics) {
  return for_each_numbers_line(path, 4, "timestamp x y theta", diagnostics,
                               [&](const std::vector<double>& v) {
                                 trajectory->push_back({v[0], {v[1], v[2], v[3]}});
                               });
}

std::string format_trajectory_2d(const std::vector<TimedPose>& trajectory) {
  std::string out = "# timestamp x y theta (s, m, rad)\n";
  for (const TimedPose& p : trajectory)
    out +=
        fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", p.timestamp, p.pose.x, p.pose.y, p.pose.theta);
  return out;
}

}  // namespace storey
