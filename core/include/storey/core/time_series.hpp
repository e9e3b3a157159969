// Lookups by time in the readings of a recording: vectors in time order whose elements carry a
// `timestamp` (s) — laser scans, odometry, IMU readings, stereo frames, truth samples, trajectory
// poses. One definition of "the reading at t" for every stage.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace storey {

// The index of the first reading at or after `t` (series.size() when all are before it).
template <typename Reading>
std::size_t first_at_or_after(const std::vector<Reading>& series, double t) {
  return static_cast<std::size_t>(
      std::lower_bound(series.begin(), series.end(), t,
                       [](const Reading& r, double x) { return r.timestamp < x; }) -
      series.begin());
}

// Which of two readings as near as each other to a time is the nearest.
enum class Tie { kLater, kEarlier };

// The index of the reading nearest `t` (of two as near, the `tie` one). The series must not be
// empty.
template <typename Reading>
std::size_t nearest_index(const std::vector<Reading>& series, double t, Tie tie = Tie::kLater) {
  std::size_t i = first_at_or_after(series, t);
  if (i == series.size()) --i;
  if (i > 0) {
    const double before = std::abs(series[i - 1].timestamp - t);
    const double after = std::abs(series[i].timestamp - t);
    if (before < after || (tie == Tie::kEarlier && before == after)) --i;
  }
  return i;
}

// The reading nearest `t` (see nearest_index); nullptr for an empty series.
template <typename Reading>
const Reading* nearest_reading(const std::vector<Reading>& series, double t,
                               Tie tie = Tie::kLater) {
  return series.empty() ? nullptr : &series[nearest_index(series, t, tie)];
}

}  // namespace storey
