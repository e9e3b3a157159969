// The IMU check of the stairs and ramps fusion (paper 004, section 5): once the robot has driven
// on past a detection, what it climbed says whether the detection was a flight, which kind and
// which way; the IMU's held pitch says where the robot drove on it.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "ground_imu.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/statistics.hpp"

namespace storey::semantics::detail {
namespace {

// One odometry step after a detection: its end time, its length, the IMU's pitch over it.
struct Step {
  double end, ds, pitch;
};

// When the robot had driven `check_distance` on along its heading at time t, turning less than
// `max_turn_deg`; nullopt if it did not.
std::optional<double> check_time(const ImuTrack& track, double t, const GroundFusionOptions& o) {
  const auto start = track.odometry_at(t);
  const Eigen::Vector2d origin(start->pose.x, start->pose.y);
  const Eigen::Vector2d heading(std::cos(start->pose.theta), std::sin(start->pose.theta));
  for (auto it = start; it != track.odometry.end(); ++it) {
    double turn = wrap_angle(it->pose.theta - start->pose.theta);
    if (std::abs(turn) > o.max_turn_deg * kRadiansPerDegree) break;
    if ((Eigen::Vector2d(it->pose.x, it->pose.y) - origin).dot(heading) >= o.check_distance) {
      if (it->timestamp > 0.0) return it->timestamp;
      break;
    }
  }
  return std::nullopt;
}

// The odometry steps from `from` to `until` with the IMU's pitch, and the height climbed over
// them (odometry's distance, the IMU's pitch; nose up is a negative pitch).
std::vector<Step> climb_steps(const ImuTrack& track, double from, double until, double* climb) {
  std::vector<Step> steps;
  *climb = 0.0;
  for (auto it = track.odometry_at(from);
       it + 1 != track.odometry.end() && (it + 1)->timestamp <= until; ++it) {
    steps.push_back({(it + 1)->timestamp,
                     std::hypot((it + 1)->pose.x - it->pose.x, (it + 1)->pose.y - it->pose.y),
                     tilt_at(track.imu, 0.5 * (it->timestamp + (it + 1)->timestamp)).pitch});
    *climb -= std::sin(steps.back().pitch) * steps.back().ds;
  }
  return steps;
}

// Level all the way (no climb): a false positive. Else the robot drove onto it, and how steeply
// and which way says what it was.
GroundClass climbed_class(double climb, double steepest, const GroundFusionOptions& o) {
  if (std::abs(climb) < o.min_climb) return GroundClass::kFlat;
  const bool up = climb > 0.0;
  return steepest >= o.stairs_pitch_deg * kRadiansPerDegree
             ? (up ? GroundClass::kStairsUp : GroundClass::kStairsDown)
             : (up ? GroundClass::kRampUp : GroundClass::kRampDown);
}

// Where the robot drove on it: about the steepest held pitch (less the level pitch) within the
// stretch that climbed (or fell) the most, not a threshold's jolt on the way, out to where it
// falls below half of that. nullopt where it never tilted `min_tilt_deg`.
std::optional<std::pair<std::size_t, std::size_t>> locate_crossing(const ImuTrack& track,
                                                                   const std::vector<Step>& steps,
                                                                   double climb, double first_time,
                                                                   const GroundFusionOptions& o) {
  const std::vector<double>& held = track.held;
  const std::size_t readings = track.imu.size();
  const double sign = climb > 0.0 ? -1.0 : 1.0;  // nose up is a negative pitch
  const auto tilt_of = [&](std::size_t i) { return sign * (held[i] - track.level); };
  double height = 0.0, lowest = 0.0, best = 0.0, lowest_time = first_time;
  double from_time = lowest_time, to_time = lowest_time;
  for (const Step& step : steps) {
    height += std::sin(sign * (step.pitch - track.level)) * step.ds;
    if (height < lowest) lowest = height, lowest_time = step.end;
    if (height - lowest > best) best = height - lowest, from_time = lowest_time, to_time = step.end;
  }
  std::size_t peak = readings;
  for (std::size_t i = track.imu_index(from_time); i < track.imu_index(to_time) && i < readings;
       ++i)
    if (peak == readings || tilt_of(i) > tilt_of(peak)) peak = i;
  if (peak == readings || tilt_of(peak) < o.min_tilt_deg * kRadiansPerDegree) return std::nullopt;
  const double half = 0.5 * tilt_of(peak);
  std::size_t on = peak, off = peak;
  while (on > 0 && tilt_of(on - 1) >= half) --on;
  while (off + 1 < readings && tilt_of(off + 1) >= half) ++off;
  return std::make_pair(on, off);
}

}  // namespace

std::vector<double> held_pitches(const std::vector<ImuReading>& imu, double hold) {
  std::vector<double> held(imu.size());
  std::vector<double> window;
  for (std::size_t i = 0, lo = 0, hi = 0; i < imu.size(); ++i) {
    while (imu[lo].timestamp < imu[i].timestamp - 0.5 * hold) ++lo;
    while (hi < imu.size() && imu[hi].timestamp <= imu[i].timestamp + 0.5 * hold) ++hi;
    window.clear();
    for (std::size_t j = lo; j < hi; ++j) window.push_back(imu[j].pitch);
    held[i] = quantile(window, 0.5);
  }
  return held;
}

double level_pitch(const std::vector<GroundClass>& classes, const std::vector<GroundFrame>& frames,
                   const std::vector<ImuReading>& imu) {
  std::vector<double> flat;
  for (std::size_t f = 0; f < frames.size(); ++f)
    if (classes[f] == GroundClass::kFlat) flat.push_back(tilt_at(imu, frames[f].timestamp).pitch);
  return quantile(std::move(flat), 0.5);
}

std::vector<ImuCrossing> check_runs_by_imu(const std::vector<GroundFrame>& frames,
                                           const ImuTrack& track, const GroundFusionOptions& o,
                                           std::vector<GroundClass>* classes) {
  std::vector<GroundClass>& out = *classes;
  const std::size_t n = frames.size();
  std::vector<ImuCrossing> crossings;
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b + 1 < n && out[b + 1] == out[a]) ++b;
    const std::optional<double> reached =
        out[a] != GroundClass::kFlat ? check_time(track, frames[b].timestamp, o) : std::nullopt;
    if (reached) {
      double climb = 0.0;
      const std::vector<Step> steps = climb_steps(track, frames[a].timestamp, *reached, &climb);
      const std::size_t lo = track.imu_index(frames[a].timestamp), hi = track.imu_index(*reached);
      double steepest = 0.0;
      for (std::size_t i = lo; i < hi && i < track.imu.size(); ++i)
        steepest = std::max(steepest, std::abs(track.held[i]));
      const GroundClass c = climbed_class(climb, steepest, o);
      for (std::size_t f = a; f <= b; ++f) out[f] = c;
      if (c != GroundClass::kFlat)
        if (const auto at = locate_crossing(track, steps, climb, frames[a].timestamp, o))
          crossings.push_back({c, a, at->first, at->second});
    }
    a = b + 1;
  }
  return crossings;
}

}  // namespace storey::semantics::detail
