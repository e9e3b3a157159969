// Training and measuring the stairs and ramps classifier on labelled runs (ground_training.hpp).
#include "storey/semantics/ground_training.hpp"

namespace storey::semantics {

void GroundTrainingSet::add(const RunGroundFrames& frames) {
  for (std::size_t i = 0; i < frames.features.size(); ++i) {
    if (!frames.truth[i]) {
      ++unscored;
      continue;
    }
    features.push_back(frames.features[i]);
    labels.push_back(*frames.truth[i]);
    ++per_class[static_cast<std::size_t>(*frames.truth[i])];
  }
}

void GroundClassifierErrors::add(const GroundClassifier& model, const LabelledRun& run,
                                 const GroundFusionOptions& fusion) {
  const RunGroundFrames& frames = run.frames;
  std::vector<GroundFrame> classified;
  classified.reserve(frames.features.size());
  for (std::size_t i = 0; i < frames.features.size(); ++i)
    classified.push_back({frames.timestamps[i], model.classify(frames.features[i])});
  const std::vector<GroundClass> fused_classes =
      fuse_ground_classes(classified, run.imu, run.odometry, fusion);
  for (std::size_t i = 0; i < classified.size(); ++i) {
    if (!frames.truth[i]) {
      ++unscored;
      continue;
    }
    per_frame.add(*frames.truth[i], most_likely(classified[i].probabilities));
    fused.add(*frames.truth[i], fused_classes[i]);
  }
}

GroundClassifierErrors evaluate_ground_classifier(const GroundClassifier& model,
                                                  const LabelledRun& run,
                                                  const GroundFusionOptions& fusion) {
  GroundClassifierErrors errors;
  errors.add(model, run, fusion);
  return errors;
}

GroundTrainingResult train_ground_classifier(const GroundTrainingSet& training,
                                             const std::vector<LabelledRun>& held_out,
                                             const GroundTrainingOptions& options,
                                             const GroundFusionOptions& fusion) {
  GroundTrainingResult result{GroundClassifier::train(training.features, training.labels,
                                                      classifier_profile_options(), options),
                              {},
                              {}};
  for (std::size_t i = 0; i < training.features.size(); ++i)
    result.training.add(training.labels[i],
                        most_likely(result.model.classify(training.features[i])));
  for (const LabelledRun& run : held_out) result.held_out.add(result.model, run, fusion);
  return result;
}

}  // namespace storey::semantics
