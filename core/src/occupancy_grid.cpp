#include "storey/core/occupancy_grid.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace storey {
namespace {

constexpr float kFree = -0.4f, kOccupied = 0.85f, kClamp = 8.0f;

}  // namespace

OccupancyGrid::OccupancyGrid(double resolution, Eigen::Vector2d origin, int width, int height)
    : resolution_(resolution),
      origin_(origin),
      width_(std::max(width, 1)),
      height_(std::max(height, 1)),
      log_odds_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0.0f) {}

Eigen::Vector2i OccupancyGrid::cell(const Eigen::Vector2d& p) const {
  return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
          static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
}

Eigen::Vector2d OccupancyGrid::centre(int col, int row) const {
  return origin_ + resolution_ * Eigen::Vector2d(col + 0.5, row + 0.5);
}

double OccupancyGrid::probability(int col, int row) const {
  return 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(log_odds(col, row))));
}

void OccupancyGrid::add_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit) {
  // Bresenham between the two cells.
  const Eigen::Vector2i a = cell(from), b = cell(to);
  int x = a.x(), y = a.y();
  const int dx = std::abs(b.x() - x), dy = -std::abs(b.y() - y);
  const int sx = x < b.x() ? 1 : -1, sy = y < b.y() ? 1 : -1;
  int err = dx + dy;
  while (x != b.x() || y != b.y()) {
    if (contains(x, y)) set_log_odds(x, y, std::max(log_odds(x, y) + kFree, -kClamp));
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
  if (contains(x, y))
    set_log_odds(x, y,
                 hit ? std::min(log_odds(x, y) + kOccupied, kClamp)
                     : std::max(log_odds(x, y) + kFree, -kClamp));
}

void OccupancyGrid::add_scan(const LaserScan& scan, const Pose2& laser, double max_range) {
  const Eigen::Vector2d from(laser.x, laser.y);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!(r > 0.0)) continue;
    const bool hit = r < max_range;
    const double range = std::min(r, max_range);
    const double a = laser.theta + scan.angle(i);
    add_ray(from, from + range * Eigen::Vector2d(std::cos(a), std::sin(a)), hit);
  }
}

OccupancyGrid OccupancyGrid::covering(const std::vector<LaserScan>& scans,
                                      const std::vector<Pose2>& poses, double resolution,
                                      double max_range) {
  Eigen::AlignedBox2d box;
  for (std::size_t k = 0; k < scans.size() && k < poses.size(); ++k) {
    const Pose2& p = poses[k];
    box.extend(Eigen::Vector2d(p.x, p.y));
    for (std::size_t i = 0; i < scans[k].ranges.size(); ++i) {
      const double r = scans[k].ranges[i];
      if (!(r > 0.0) || r >= max_range) continue;
      const double a = p.theta + scans[k].angle(i);
      box.extend(Eigen::Vector2d(p.x + r * std::cos(a), p.y + r * std::sin(a)));
    }
  }
  if (box.isEmpty()) box = Eigen::AlignedBox2d(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1));
  const Eigen::Vector2d margin(1.0, 1.0);
  const Eigen::Vector2d origin = box.min() - margin;
  const Eigen::Vector2d size = box.sizes() + 2 * margin;
  return OccupancyGrid(resolution, origin, static_cast<int>(std::ceil(size.x() / resolution)),
                       static_cast<int>(std::ceil(size.y() / resolution)));
}

}  // namespace storey
