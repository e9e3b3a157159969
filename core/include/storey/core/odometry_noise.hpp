// The odometry error model of the simulator, and the same model laid over a log whose poses
// are already right (a SLAM-corrected log) to make a SLAM test with known truth.
//
// Each step, the true distance d along the ground and the true turn a become
//   d' = scale d + translation_sigma sqrt(d) n1
//   a' = a + rotation_sigma sqrt(|a|) n2 + drift_per_metre d
// (n1, n2 standard normal), and the odometry pose moves d' in the direction the robot truly
// moved (relative to its heading; half the turn for a smooth arc) plus half the turn's error,
// then turns by a'. The errors of a straight metre are translation_sigma (m) and
// drift_per_metre (rad); of a full turn on the spot, rotation_sigma sqrt(2 pi) (rad). Without
// noise (sigmas and drift 0, scale 1) odometry is the truth.
#pragma once

#include <cstdint>

#include "storey/core/dataset.hpp"

namespace storey {

struct OdometryNoise {
  double translation_sigma = 0.02;  // m per sqrt(m)
  double rotation_sigma = 0.02;     // rad per sqrt(rad)
  double drift_per_metre = 0.005;   // rad per metre driven, a systematic heading drift
  double scale = 1.01;              // distances read this much long (a wheel radius error)
};

// The odometry pose after one step of true distance `distance` in the direction `direction`
// (rad, from the heading at the step's start) and true turn `turn`, with the two standard
// normal draws n_translation and n_rotation.
Pose2 advance_odometry(const Pose2& odometry, double distance, double direction, double turn,
                       const OdometryNoise& noise, double n_translation, double n_rotation);

// Replaces the odometry of every scan of `log` by the model driven along the scans' own robot
// poses (taken as the truth), seeded; each laser pose keeps its offset from its robot pose.
// ODOM messages are dropped: the scans carry the odometry. Scans without a pose are left out of
// the model and keep none.
void add_odometry_noise(Dataset* log, const OdometryNoise& noise, std::uint64_t seed);

// A second model, of another shape: the noise of each step is drawn in the robot's frame, as
// GMapping's motion model and most SLAM benchmarks draw it. The true motion between two
// consecutive scans, (dx, dy) along and across the first one's heading and the turn da, with d
// its length and a = |da|, becomes
//   dx + N(0, translation_per_metre d),  dy + N(0, translation_per_metre d),
//   da + N(0, rotation_per_radian a + rotation_per_metre d)
// and the odometry pose is moved by it. Its errors are unbiased and grow with each step, not
// with its square root: a robot that creeps (many short steps) drifts less than one that jumps.
struct StepOdometryNoise {
  double translation_per_metre = 0.05;                 // m per metre of the step
  double rotation_per_radian = 0.05;                   // rad per radian of the step's turn
  double rotation_per_metre = 0.00872664625997164788;  // rad per metre (0.5 deg/m)
};
// The steps of issue 19's two noise levels: 0.5 and 2 deg of heading per metre.
StepOdometryNoise moderate_step_noise();
StepOdometryNoise harsh_step_noise();

// As add_odometry_noise, with the step model.
void add_step_odometry_noise(Dataset* log, const StepOdometryNoise& noise, std::uint64_t seed);

}  // namespace storey
