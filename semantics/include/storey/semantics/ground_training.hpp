// Training and measuring the stairs and ramps classifier (paper 004, section 5) on labelled
// runs: the frames of simulated runs whose truth says what ground each frame looked at. The
// runs themselves come from elsewhere (storey train ground-classifier simulates them with
// storey::sim); this is the part that needs no simulator.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics {

// One run's frames (read_ground_frames with a world, so each has its truth) and the readings
// the fusion's IMU check reads.
struct LabelledRun {
  RunGroundFrames frames;
  std::vector<ImuReading> imu;
  std::vector<OdometryReading> odometry;
};

// The frames that train a network: each scored frame's features and truth.
struct GroundTrainingSet {
  std::vector<std::vector<float>> features;
  std::vector<GroundClass> labels;
  std::array<std::size_t, kGroundClassCount> per_class{};  // frames of each class
  std::size_t unscored = 0;  // frames looking across a flight: no one class is right

  void add(const RunGroundFrames& frames);
};

// A classifier against the truth of labelled runs, per frame and fused over frames.
struct GroundClassifierErrors {
  ConfusionMatrix per_frame;
  ConfusionMatrix fused;
  std::size_t unscored = 0;  // frames looking across a flight, not scored

  // Classifies and fuses `run`'s frames, and counts them in.
  void add(const GroundClassifier& model, const LabelledRun& run,
           const GroundFusionOptions& fusion);
};

GroundClassifierErrors evaluate_ground_classifier(const GroundClassifier& model,
                                                  const LabelledRun& run,
                                                  const GroundFusionOptions& fusion);

// A network trained on a training set, with its errors on that set and on held-out runs.
struct GroundTrainingResult {
  GroundClassifier model;
  ConfusionMatrix training;  // the training frames, per frame
  GroundClassifierErrors held_out;
};

GroundTrainingResult train_ground_classifier(const GroundTrainingSet& training,
                                             const std::vector<LabelledRun>& held_out,
                                             const GroundTrainingOptions& options,
                                             const GroundFusionOptions& fusion);

}  // namespace storey::semantics
