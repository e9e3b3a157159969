// Degrees and radians: files and scripts speak degrees, the code radians (DESIGN.md's
// conventions). One definition of pi for every module (std::numbers).
#pragma once

#include <numbers>

namespace storey {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;
inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;

}  // namespace storey
