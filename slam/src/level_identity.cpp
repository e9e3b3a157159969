#include "storey/slam/level_identity.hpp"

#include <cmath>
#include <limits>
#include <vector>

namespace storey::slam {

ScanAgreement scan_agreement(const OccupancyGrid& map, const LaserScan& scan,
                             const Rigid2& predicted, const Rigid2& laser_in_robot,
                             double max_range, const LevelIdentityOptions& o) {
  ScanAgreement best;
  best.pose = predicted;
  // The endpoints in the robot frame.
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r <= 0.05 || r >= max_range) continue;
    const double a = scan.angle(i);
    points.push_back(laser_in_robot * Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
  }
  best.endpoints = points.size();
  if (points.empty() || map.width() == 0 || map.height() == 0) return best;
  // Cells: 0 unknown, 1 free, 2 occupied or next to an occupied one.
  const int w = map.width(), h = map.height();
  std::vector<unsigned char> state(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  const auto at = [&](int c, int r) -> unsigned char& {
    return state[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) +
                 static_cast<std::size_t>(c)];
  };
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      if (map.log_odds(c, r) == 0.0f) continue;
      const double p = map.probability(c, r);
      if (p <= 0.35 && at(c, r) == 0) at(c, r) = 1;
      if (p >= 0.65)
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc)
            if (map.contains(c + dc, r + dr)) at(c + dc, r + dr) = 2;
    }
  const double step = map.resolution();
  const int n = static_cast<int>(std::ceil(o.window / step));
  const double heading_step = o.heading_step_deg * kPi / 180.0;
  const int m = o.heading_step_deg > 0.0
                    ? static_cast<int>(std::ceil(o.heading_window_deg / o.heading_step_deg))
                    : 0;
  // The most hits; ties to the pose nearest the prediction (a heading step counted as a cell).
  double best_distance = std::numeric_limits<double>::infinity();
  for (int k = -m; k <= m; ++k) {
    const Rigid2 turned(predicted.translation(), predicted.theta() + k * heading_step);
    std::vector<Eigen::Vector2d> rotated(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      rotated[i] = turned.rotation() * points[i] + turned.translation();
    for (int iy = -n; iy <= n; ++iy)
      for (int ix = -n; ix <= n; ++ix) {
        const Eigen::Vector2d shift(ix * step, iy * step);
        std::size_t known = 0, hits = 0;
        for (const Eigen::Vector2d& p : rotated) {
          const Eigen::Vector2i cell = map.cell(p + shift);
          if (!map.contains(cell.x(), cell.y())) continue;
          const unsigned char s = at(cell.x(), cell.y());
          known += s != 0;
          hits += s == 2;
        }
        const double d = shift.squaredNorm() + (k * step) * (k * step);
        if (hits > best.hits || (hits == best.hits && d < best_distance)) {
          best.pose = Rigid2(turned.translation() + shift, turned.theta());
          best.known = known;
          best.hits = hits;
          best_distance = d;
        }
      }
  }
  return best;
}

LevelDecision decide_level(const std::vector<std::optional<ScanAgreement>>& candidates,
                           const LevelIdentityOptions& options) {
  LevelDecision d;
  std::optional<std::size_t> best;
  double best_explained = 0.0;  // the share of the scan's endpoints on the map's walls
  bool all_contradict = true;
  std::size_t mapped = 0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (!candidates[k]) {
      all_contradict = false;
      continue;
    }
    ++mapped;
    const ScanAgreement& a = *candidates[k];
    if (!a.contradicts(options)) all_contradict = false;
    const double explained = a.endpoints ? static_cast<double>(a.hits) / a.endpoints : 0.0;
    if (a.matches(options) && (!best || (*best != 0 && explained > best_explained))) {
      best = k;
      best_explained = explained;
    }
  }
  if (best) {
    d.kind = *best == 0 ? LevelDecision::Kind::kScanAgreed : LevelDecision::Kind::kRecognised;
    d.candidate = *best;
  } else if (mapped > 0 && all_contradict) {
    d.kind = LevelDecision::Kind::kToldApart;
  } else if (mapped >= 2) {
    d.kind = LevelDecision::Kind::kUndecided;
  }
  return d;
}

}  // namespace storey::slam
