#include "storey/semantics/ground_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "storey/core/rotation.hpp"

namespace storey::semantics {

std::vector<double> profile_bin_edges(const GroundProfileOptions& o) {
  std::vector<double> edges;
  const int near =
      std::max(0, static_cast<int>(std::floor((o.max_distance - o.min_distance) / o.bin + 1e-9)));
  for (int b = 0; b <= near; ++b) edges.push_back(o.min_distance + b * o.bin);
  if (o.far_distance > o.max_distance && o.far_bin > 0.0) {
    const int far =
        static_cast<int>(std::floor((o.far_distance - edges.back()) / o.far_bin + 1e-9));
    const double start = edges.back();
    for (int b = 1; b <= far; ++b) edges.push_back(start + b * o.far_bin);
  }
  return edges;  // bins + 1 edges
}

std::vector<Eigen::Vector3d> ground_points(const cv::Mat& disparity,
                                           const CameraCalibration& camera,
                                           const GroundProfileOptions& o, Tilt tilt) {
  std::vector<Eigen::Vector3d> out;
  if (disparity.type() != CV_32F) return out;
  const Eigen::Isometry3d to_robot = camera_in_robot(camera);
  const Eigen::Matrix3d level = rotation_rpy(tilt.roll, tilt.pitch, 0.0);
  const double fb = camera.fx * camera.baseline;
  const int step = std::max(1, o.stride);
  for (int v = 0; v < disparity.rows; v += step)
    for (int u = 0; u < disparity.cols; u += step) {
      const float d = disparity.at<float>(v, u);
      if (!(d > 0.0f)) continue;
      const double z = fb / d;  // the optical frame's depth
      const Eigen::Vector3d p =
          level * (to_robot * Eigen::Vector3d((u - camera.cx) * z / camera.fx,
                                              (v - camera.cy) * z / camera.fy, z));
      if (std::abs(p.y()) > o.half_width || p.x() < o.min_distance ||
          p.x() >= std::max(o.max_distance, o.far_distance))
        continue;
      out.push_back(p);
    }
  return out;
}

GroundProfile ground_profile(const std::vector<Eigen::Vector3d>& points,
                             const GroundProfileOptions& o) {
  GroundProfile out;
  const std::vector<double> edges = profile_bin_edges(o);
  const int bins = static_cast<int>(edges.size()) - 1;
  std::vector<std::vector<double>> heights(static_cast<std::size_t>(std::max(bins, 0)));
  for (const Eigen::Vector3d& p : points) {
    const auto it = std::upper_bound(edges.begin(), edges.end(), p.x());
    if (it == edges.begin() || it == edges.end()) continue;
    heights[static_cast<std::size_t>(it - edges.begin() - 1)].push_back(p.z());
  }
  for (int b = 0; b < bins; ++b) {
    std::vector<double>& h = heights[static_cast<std::size_t>(b)];
    out.distance.push_back(
        0.5 * (edges[static_cast<std::size_t>(b)] + edges[static_cast<std::size_t>(b + 1)]));
    out.points.push_back(static_cast<int>(h.size()));
    if (static_cast<int>(h.size()) < std::max(1, o.min_points)) {
      out.height.push_back(std::numeric_limits<double>::quiet_NaN());
      out.spread.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    std::sort(h.begin(), h.end());
    out.height.push_back(h[h.size() / 2]);
    out.spread.push_back(h[h.size() * 3 / 4] - h[h.size() / 4]);
  }
  return out;
}

GroundProfile ground_profile(const cv::Mat& disparity, const CameraCalibration& camera,
                             const GroundProfileOptions& o, Tilt tilt) {
  return ground_profile(ground_points(disparity, camera, o, tilt), o);
}

std::optional<FloorLine> fit_floor(const GroundProfile& profile, const FloorFitOptions& o) {
  std::vector<std::pair<double, double>> bins;  // (distance, height)
  for (std::size_t b = 0; b < profile.distance.size(); ++b)
    if (profile.distance[b] < o.max_distance && std::abs(profile.height[b]) <= o.max_height)
      bins.push_back({profile.distance[b], profile.height[b]});
  const auto fit =
      [&](const std::vector<std::pair<double, double>>& v) -> std::optional<FloorLine> {
    if (static_cast<int>(v.size()) < std::max(2, o.min_bins)) return std::nullopt;
    double mx = 0.0, mz = 0.0;
    for (const auto& [x, z] : v) mx += x, mz += z;
    mx /= static_cast<double>(v.size()), mz /= static_cast<double>(v.size());
    double sxx = 0.0, sxz = 0.0;
    for (const auto& [x, z] : v) sxx += (x - mx) * (x - mx), sxz += (x - mx) * (z - mz);
    if (sxx <= 0.0) return std::nullopt;
    FloorLine line;
    line.slope = sxz / sxx;
    line.offset = mz - line.slope * mx;
    return line;
  };
  const std::optional<FloorLine> first = fit(bins);
  if (!first) return std::nullopt;
  std::vector<std::pair<double, double>> kept;
  for (const auto& [x, z] : bins)
    if (std::abs(z - first->offset - first->slope * x) <= o.max_residual) kept.push_back({x, z});
  return fit(kept);
}

}  // namespace storey::semantics
