// Occupancy maps painted as a laser would leave them, for the semantics tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "storey/core/occupancy_grid.hpp"

namespace storey::semantics::painted {

struct TruthWall {
  Eigen::Vector2d from, to;
  double thickness;
};

// A map as a laser would leave it: cells inside a wall body next to free space are occupied
// (the faces it hit), the rest of a body and everything outside the rooms unknown, the rooms
// free. `inside` says whether a point is in the building's rooms or walls.
inline OccupancyGrid paint(const std::vector<TruthWall>& walls,
                           const std::function<bool(const Eigen::Vector2d&)>& inside,
                           Eigen::Vector2d origin = {-1.0, -1.0}, int width = 240, int height = 160,
                           double resolution = 0.05) {
  OccupancyGrid grid(resolution, origin, width, height);
  const auto in_wall = [&](const Eigen::Vector2d& p) {
    for (const TruthWall& w : walls) {
      const Eigen::Vector2d d = (w.to - w.from).normalized(), n(-d.y(), d.x());
      const double along = d.dot(p - w.from), across = n.dot(p - w.from);
      if (along >= 0.0 && along <= (w.to - w.from).norm() && std::abs(across) <= 0.5 * w.thickness)
        return true;
    }
    return false;
  };
  std::vector<int> state(static_cast<std::size_t>(width * height), 0);  // 1 free, 2 wall body
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const Eigen::Vector2d p = grid.centre(c, r);
      state[static_cast<std::size_t>(r * width + c)] = in_wall(p) ? 2 : inside(p) ? 1 : 0;
    }
  const auto at = [&](int c, int r) {
    return c < 0 || r < 0 || c >= width || r >= height
               ? 0
               : state[static_cast<std::size_t>(r * width + c)];
  };
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      if (at(c, r) == 1) grid.set_log_odds(c, r, -2.0f);
      if (at(c, r) == 2 &&
          (at(c - 1, r) == 1 || at(c + 1, r) == 1 || at(c, r - 1) == 1 || at(c, r + 1) == 1))
        grid.set_log_odds(c, r, 2.0f);
    }
  return grid;
}

// Two rooms of 5 x 6 m side by side, seen from inside: the outer walls show one face, the
// partition both, with a 1 m doorway in it.
struct TwoRooms {
  std::vector<TruthWall> walls = {{{0, 0}, {10, 0}, 0.15},  {{10, 0}, {10, 6}, 0.15},
                                  {{10, 6}, {0, 6}, 0.15},  {{0, 6}, {0, 0}, 0.15},
                                  {{5, 0}, {5, 2.5}, 0.15}, {{5, 3.5}, {5, 6}, 0.15}};
  std::function<bool(const Eigen::Vector2d&)> inside = [](const Eigen::Vector2d& p) {
    return p.x() > 0 && p.x() < 10 && p.y() > 0 && p.y() < 6;
  };
  OccupancyGrid map = paint(walls, inside);
};

}  // namespace storey::semantics::painted
