#include "train.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "storey/core/file_io.hpp"
#include "storey/core/progress.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/ground_classifier.hpp"
#include "storey/sim/ground_worlds.hpp"

namespace storey::cli {
namespace {

namespace fs = std::filesystem;
using semantics::GroundClass;

constexpr int kInputError = 2;

struct WorldFrames {
  unsigned long long seed = 0;
  Dataset dataset;
  semantics::RunGroundFrames frames;
};

// The world of `seed`, simulated into WORK/world_SEED/run unless it is there already, and read.
bool world_frames(const TrainRequest& r, unsigned long long seed, ProgressBar& bar,
                  const std::string& stage, WorldFrames* out) {
  const fs::path dir = fs::path(r.work) / fmt::format("world_{}", seed);
  const fs::path run = dir / "run";
  DiagnosticList diagnostics;
  if (!sim::ensure_ground_world(
          seed, dir, r.egl,
          [&](double f) { bar.update(fmt::format("{}: world {}", stage, seed), f); },
          diagnostics)) {
    std::fputs(diagnostics.to_string().c_str(), stderr);
    return false;
  }
  bar.update(fmt::format("{}: reading world {}", stage, seed), 1.0);
  std::optional<Dataset> d = read_dataset(run, diagnostics);
  const std::optional<script::Scene> truth =
      d ? script::load_scene(run / "truth" / "world.scene", {}, diagnostics) : std::nullopt;
  if (!d || !truth) {
    std::fputs(diagnostics.to_string().c_str(), stderr);
    return false;
  }
  std::string why;
  out->seed = seed;
  if (!semantics::read_ground_frames(run, *d, semantics::classifier_profile_options(), &*truth,
                                     semantics::GroundLabelOptions{}, &out->frames, &why)) {
    std::fprintf(stderr, "error: %s\n", why.c_str());
    return false;
  }
  out->dataset = std::move(*d);
  return true;
}

}  // namespace

int run_train_ground_classifier(const TrainRequest& r) {
  if (r.work.empty() || r.output.empty()) {
    std::fprintf(stderr, "storey train ground-classifier: error: --work and -o are required\n");
    return kInputError;
  }
  if (r.held_out_seed <= r.worlds) {
    std::fprintf(stderr,
                 "storey train ground-classifier: error: the held-out seeds (from %d) overlap "
                 "the training worlds (1..%d)\n",
                 r.held_out_seed, r.worlds);
    return kInputError;
  }
  auto bar = std::make_unique<ProgressBar>("storey train", ProgressBar::terminal_attached());
  std::vector<std::vector<float>> features;
  std::vector<GroundClass> labels;
  std::array<std::size_t, semantics::kGroundClassCount> per_class{};
  std::size_t unscored = 0;
  for (int seed = 1; seed <= r.worlds; ++seed) {
    WorldFrames w;
    if (!world_frames(r, static_cast<unsigned long long>(seed), *bar, "training", &w)) return 1;
    for (std::size_t i = 0; i < w.frames.features.size(); ++i) {
      if (!w.frames.truth[i]) {
        ++unscored;
        continue;
      }
      features.push_back(w.frames.features[i]);
      labels.push_back(*w.frames.truth[i]);
      ++per_class[static_cast<std::size_t>(*w.frames.truth[i])];
    }
  }
  std::vector<WorldFrames> held_out(static_cast<std::size_t>(r.held_out));
  for (int i = 0; i < r.held_out; ++i)
    if (!world_frames(r, static_cast<unsigned long long>(r.held_out_seed + i), *bar, "held out",
                      &held_out[static_cast<std::size_t>(i)]))
      return 1;
  bar->update("training the network", 0.0);
  semantics::GroundTrainingOptions options;
  options.hidden = {r.hidden};
  options.iterations = r.iterations;
  const semantics::GroundClassifier model = semantics::GroundClassifier::train(
      features, labels, semantics::classifier_profile_options(), options);
  bar.reset();
  std::printf("training: %d worlds, %zu frames (", r.worlds, features.size());
  for (int c = 0; c < semantics::kGroundClassCount; ++c)
    std::printf("%s%s %zu", c ? ", " : "",
                std::string(semantics::ground_class_name(static_cast<GroundClass>(c))).c_str(),
                per_class[static_cast<std::size_t>(c)]);
  std::printf("), %zu looking across a flight left out\n", unscored);

  semantics::ConfusionMatrix train_matrix, frame_matrix, fused_matrix;
  for (std::size_t i = 0; i < features.size(); ++i)
    train_matrix.add(labels[i], semantics::most_likely(model.classify(features[i])));
  for (const WorldFrames& w : held_out) {
    std::vector<semantics::GroundFrame> frames;
    for (std::size_t i = 0; i < w.frames.features.size(); ++i)
      frames.push_back({w.frames.timestamps[i], model.classify(w.frames.features[i])});
    const std::vector<GroundClass> fused = semantics::fuse_ground_classes(
        frames, w.dataset.imu, w.dataset.odometry, semantics::GroundFusionOptions{});
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (!w.frames.truth[i]) continue;
      frame_matrix.add(*w.frames.truth[i], semantics::most_likely(frames[i].probabilities));
      fused_matrix.add(*w.frames.truth[i], fused[i]);
    }
  }
  std::printf("\ntraining frames, per frame:\n%s", train_matrix.to_text().c_str());
  std::printf("\nheld-out worlds (%d, seeds %d..%d), per frame:\n%s", r.held_out, r.held_out_seed,
              r.held_out_seed + r.held_out - 1, frame_matrix.to_text().c_str());
  std::printf("\nheld-out worlds, fused over frames and filtered by the IMU:\n%s",
              fused_matrix.to_text().c_str());
  std::string why;
  if (!model.write(r.output, &why)) {
    std::fprintf(stderr, "%s: error: %s\n", r.output.c_str(), why.c_str());
    return kInputError;
  }
  std::fprintf(stderr, "wrote %s\n", r.output.c_str());
  return 0;
}

}  // namespace storey::cli
