#include "storey/semantics/ground_training.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace storey::semantics {
namespace {

// Made-up features of 80 values (a profile of 26 bins): flat ground is level, stairs up a
// ladder from 1.5 m on; a little deterministic noise on each.
std::vector<float> features_of(GroundClass c, int i) {
  std::vector<float> f(80, 0.0f);
  for (int b = 0; b < 26; ++b) {
    const double d = 0.45 + 0.1 * b;
    const double height =
        c == GroundClass::kStairsUp && d > 1.5 ? 0.8 * std::floor((d - 1.5) / 0.3 + 1) : 0.0;
    f[static_cast<std::size_t>(b)] =
        static_cast<float>(height) + 0.02f * static_cast<float>((i * 7 + b * 13) % 11 - 5);
    f[static_cast<std::size_t>(26 + b)] = 1.0f;
  }
  return f;
}

// A run of frames 0.1 s apart whose truth is `truth` (nullopt: looking across a flight).
LabelledRun labelled_run(const std::vector<std::optional<GroundClass>>& truth, int seed) {
  LabelledRun run;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    run.frames.timestamps.push_back(0.1 * static_cast<double>(i));
    run.frames.tilts.push_back({});
    run.frames.features.push_back(
        features_of(truth[i].value_or(GroundClass::kFlat), seed + static_cast<int>(i)));
    run.frames.truth.push_back(truth[i]);
  }
  return run;
}

std::vector<std::optional<GroundClass>> flat_then_stairs(int flat, int stairs) {
  std::vector<std::optional<GroundClass>> truth(static_cast<std::size_t>(flat), GroundClass::kFlat);
  truth.insert(truth.end(), static_cast<std::size_t>(stairs), GroundClass::kStairsUp);
  return truth;
}

TEST(GroundTrainingSet, KeepsTheScoredFramesAndCountsEachClass) {
  std::vector<std::optional<GroundClass>> truth = flat_then_stairs(5, 3);
  truth.insert(truth.begin() + 5, std::nullopt);
  GroundTrainingSet set;
  set.add(labelled_run(truth, 0).frames);
  EXPECT_EQ(set.features.size(), 8u);
  EXPECT_EQ(set.labels.size(), 8u);
  EXPECT_EQ(set.per_class[static_cast<std::size_t>(GroundClass::kFlat)], 5u);
  EXPECT_EQ(set.per_class[static_cast<std::size_t>(GroundClass::kStairsUp)], 3u);
  EXPECT_EQ(set.unscored, 1u);
  EXPECT_EQ(set.labels[5], GroundClass::kStairsUp);
}

TEST(TrainGroundClassifier, LearnsTheTrainingRunsAndMeasuresTheHeldOutOnes) {
  GroundTrainingSet training;
  for (int r = 0; r < 4; ++r) training.add(labelled_run(flat_then_stairs(40, 40), 100 * r).frames);
  std::vector<std::optional<GroundClass>> truth = flat_then_stairs(30, 30);
  truth[29] = std::nullopt;  // at the flight's foot, looking across it
  const std::vector<LabelledRun> held_out = {labelled_run(truth, 7000)};
  GroundTrainingOptions options;
  options.hidden = {8};
  options.iterations = 200;
  const GroundTrainingResult result =
      train_ground_classifier(training, held_out, options, GroundFusionOptions{});
  EXPECT_EQ(result.training.total(), 320u);
  EXPECT_GE(result.training.accuracy(), 0.95);
  EXPECT_EQ(result.held_out.unscored, 1u);
  EXPECT_EQ(result.held_out.per_frame.total(), 59u);
  EXPECT_EQ(result.held_out.fused.total(), 59u);
  EXPECT_GE(result.held_out.per_frame.accuracy(), 0.95);
  EXPECT_GE(result.held_out.fused.accuracy(), 0.95);
  // The same errors as measuring the trained model on its own.
  const GroundClassifierErrors again =
      evaluate_ground_classifier(result.model, held_out[0], GroundFusionOptions{});
  EXPECT_EQ(again.per_frame.counts, result.held_out.per_frame.counts);
  EXPECT_EQ(again.fused.counts, result.held_out.fused.counts);
}

}  // namespace
}  // namespace storey::semantics
