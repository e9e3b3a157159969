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
#include <random>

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

}  // namespace storey
