// Degrees and radians: files and scripts speak degrees, the code radians (DESIGN.md's
// conventions). One definition of pi for every module (std::numbers).
#pragma once

#include <cmath>
#include <numbers>

namespace storey {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

// An angle in [-pi, pi] (std::remainder by a turn).
inline double wrap_angle(double a) {
  return std::remainder(a, 2.0 * kPi);
}

}  // namespace storey
