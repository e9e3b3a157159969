// The IMU's part of the stairs and ramps fusion (private to semantics): the readings a run of
// frames is checked against, the check itself, and where the robot drove on what it confirmed.
#pragma once

#include <cstddef>
#include <vector>

#include "storey/core/time_series.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics::detail {

// The IMU and odometry of a run, with the pitch each IMU reading held and the level pitch.
struct ImuTrack {
  const std::vector<ImuReading>& imu;
  const std::vector<OdometryReading>& odometry;  // two readings at least
  std::vector<double> held;  // the pitch held for `hold` about each IMU reading (its median)
  double level = 0.0;        // the level pitch (the IMU's bias): the median over frames fused flat

  // The first odometry reading at or after t, or the last.
  std::vector<OdometryReading>::const_iterator odometry_at(double t) const {
    return odometry.begin() + static_cast<std::ptrdiff_t>(
                                  std::min(first_at_or_after(odometry, t), odometry.size() - 1));
  }
  std::size_t imu_index(double t) const { return first_at_or_after(imu, t); }
};

// The pitch held for `hold` s about each IMU reading: the median over it (a bump's jolt is
// shorter).
std::vector<double> held_pitches(const std::vector<ImuReading>& imu, double hold);

// The median pitch at the frames fused flat; 0 with none.
double level_pitch(const std::vector<GroundClass>& classes, const std::vector<GroundFrame>& frames,
                   const std::vector<ImuReading>& imu);

// A run of frames the IMU confirmed: its class, its first frame, and the IMU readings where the
// robot tilted onto it and came off it.
struct ImuCrossing {
  GroundClass c = GroundClass::kFlat;
  std::size_t first_frame = 0;
  std::size_t on = 0, off = 0;
};

// The IMU check of every run of one class that is not flat (GroundFusionOptions): the run's
// frames get the class the robot's climb says (flat for a false positive); the runs confirmed
// and located are returned.
std::vector<ImuCrossing> check_runs_by_imu(const std::vector<GroundFrame>& frames,
                                           const ImuTrack& track, const GroundFusionOptions& o,
                                           std::vector<GroundClass>* classes);

}  // namespace storey::semantics::detail
