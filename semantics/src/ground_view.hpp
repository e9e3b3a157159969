// What a frame looks at on the ground ahead (private to semantics): the points the training
// labels and the IMU's placing count on a flight's footprint, by one rule.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics::detail {

// The points the labels look at: `view`'s, from `near` to `far` along the heading.
inline int view_points(const GroundLabelOptions& view) {
  int n = 0;
  for (double d = view.near; d <= view.far + 1e-9; d += view.step) ++n;
  return n;
}

// How many of those points, from `at` along `heading`, fall on the rectangle from `foot` along
// `axis`, `length` long and `width` wide.
inline int view_points_on(const Eigen::Vector2d& at, const Eigen::Vector2d& heading,
                          const Eigen::Vector2d& foot, const Eigen::Vector2d& axis, double length,
                          double width, const GroundLabelOptions& view) {
  const Eigen::Vector2d side(-axis.y(), axis.x());
  int inside = 0;
  for (double d = view.near; d <= view.far + 1e-9; d += view.step) {
    const Eigen::Vector2d q = at + d * heading - foot;
    const double u = q.dot(axis), v = q.dot(side);
    if (u >= 0.0 && u <= length && std::abs(v) <= width / 2.0) ++inside;
  }
  return inside;
}

}  // namespace storey::semantics::detail
