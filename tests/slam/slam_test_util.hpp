// Scans drawn in the test: a laser in a room of straight walls, ranges by exact ray casting.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/slam/rigid2.hpp"

namespace storey::slam::test {

struct Segment {
  Eigen::Vector2d a, b;
};

// An L-shaped room 12 x 8 m with a pillar and a short wall, so that no pose looks like another.
inline std::vector<Segment> test_room() {
  const auto poly = [](std::vector<Eigen::Vector2d> p, std::vector<Segment>* out) {
    for (std::size_t i = 0; i < p.size(); ++i) out->push_back({p[i], p[(i + 1) % p.size()]});
  };
  std::vector<Segment> s;
  poly({{-2, -2}, {10, -2}, {10, 3}, {4, 3}, {4, 6}, {-2, 6}}, &s);
  poly({{1, 1}, {1.6, 1}, {1.6, 1.5}, {1, 1.5}}, &s);
  s.push_back({{6, -2}, {6, -1.0}});
  s.push_back({{-2, 4}, {0.5, 4}});
  // Walls through cell centres of a 5 cm grid, not along cell edges, where a return would fall
  // on either side by rounding.
  for (Segment& g : s) {
    g.a.array() += 0.025;
    g.b.array() += 0.025;
  }
  return s;
}

inline double cast_ray(const std::vector<Segment>& world, const Eigen::Vector2d& o,
                       const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : world) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
  }
  return best;
}

// A 360-beam scan over 360 degrees from `laser` (map frame), readings beyond max_range as
// max_range (no return).
inline LaserScan scan_at(const std::vector<Segment>& world, const Rigid2& laser,
                         double max_range = 20.0, int beams = 360) {
  LaserScan scan;
  scan.start_angle = -3.14159265358979323846;
  scan.angular_resolution = 2.0 * 3.14159265358979323846 / beams;
  scan.max_range = max_range;
  for (int i = 0; i < beams; ++i) {
    const double a = laser.theta() + scan.angle(static_cast<std::size_t>(i));
    const double r = cast_ray(world, laser.translation(), {std::cos(a), std::sin(a)});
    scan.ranges.push_back(std::min(r, max_range));
  }
  return scan;
}

}  // namespace storey::slam::test
