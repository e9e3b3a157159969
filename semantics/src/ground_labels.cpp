// The truth's class of the ground ahead of a robot in a world (truth_ground_class): the labels
// the stairs and ramps classifier is trained and measured on.
#include <cmath>

#include "ground_view.hpp"
#include "storey/core/angles.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics {

using detail::view_points;
using detail::view_points_on;

std::optional<GroundClass> truth_ground_class(const script::Scene& world, const Pose3& robot,
                                              const GroundLabelOptions& o) {
  const Eigen::Vector2d heading(std::cos(robot.yaw), std::sin(robot.yaw));
  const int samples = view_points(o);
  struct Vote {
    int count = 0;
    double direction = 0.0;  // cos of the robot's heading against the element's, times its rise
  };
  Vote stairs, ramp;
  for (const script::Element& e : world.elements()) {
    const std::optional<script::FlightFootprint> f = script::flight_footprint(e);
    if (!f) continue;
    const Eigen::Vector2d axis(std::cos(f->yaw), std::sin(f->yaw));
    const int inside = view_points_on(Eigen::Vector2d(robot.x, robot.y), heading,
                                      Eigen::Vector2d(f->x, f->y), axis, f->length, f->width, o);
    Vote& vote = e.kind() == "stairs" ? stairs : ramp;
    if (inside > vote.count) {
      vote.count = inside;
      vote.direction = heading.dot(axis) * (f->rise >= 0 ? 1.0 : -1.0);
    }
  }
  const Vote& v = stairs.count >= ramp.count ? stairs : ramp;
  if (samples == 0 || v.count < o.share * samples) return GroundClass::kFlat;
  if (std::abs(v.direction) < std::cos(o.max_angle_deg * kRadiansPerDegree)) return std::nullopt;
  const bool up = v.direction > 0;
  if (&v == &stairs) return up ? GroundClass::kStairsUp : GroundClass::kStairsDown;
  return up ? GroundClass::kRampUp : GroundClass::kRampDown;
}

}  // namespace storey::semantics
