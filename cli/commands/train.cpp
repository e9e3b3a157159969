// storey train ground-classifier: generates worlds (storey/sim/ground_worlds.hpp), drives the
// simulated robot through each, and trains the stairs and ramps classifier on their stereo
// frames (storey/semantics/ground_training.hpp); the held-out worlds measure it, per frame and
// fused.
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "../command.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/progress.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/ground_training.hpp"
#include "storey/sim/ground_worlds.hpp"

namespace storey::cli {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::string work;    // where the worlds and their runs are kept (reused when there)
  std::string output;  // the model file
  int worlds = 148;    // training worlds, seeds 1..worlds
  int held_out = 16;   // held-out worlds, seeds held_out_seed..
  int held_out_seed = 1001;
  int hidden = 48;
  int iterations = 2000;
};

// The world of `seed`, simulated into WORK/world_SEED/run unless it is there already, and read
// with its truth; false, the error printed, when it cannot be.
bool world_frames(const TrainArgs& args, unsigned long long seed, ProgressBar& bar,
                  const std::string& stage, semantics::LabelledRun* out) {
  const fs::path dir = fs::path(args.work) / fmt::format("world_{}", seed);
  const fs::path run = dir / "run";
  DiagnosticList diagnostics;
  if (!sim::ensure_ground_world(
          seed, dir, renderer::EglOptions{},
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
  if (!semantics::read_ground_frames(run, *d, semantics::classifier_profile_options(), &*truth,
                                     semantics::GroundLabelOptions{}, &out->frames, diagnostics)) {
    std::fputs(diagnostics.to_string().c_str(), stderr);
    return false;
  }
  out->imu = std::move(d->imu);
  out->odometry = std::move(d->odometry);
  return true;
}

void print_training(const TrainArgs& args, const semantics::GroundTrainingSet& training,
                    const semantics::GroundTrainingResult& result) {
  std::printf("training: %d worlds, %zu frames (", args.worlds, training.features.size());
  for (int c = 0; c < semantics::kGroundClassCount; ++c)
    std::printf(
        "%s%s %zu", c ? ", " : "",
        std::string(semantics::ground_class_name(static_cast<semantics::GroundClass>(c))).c_str(),
        training.per_class[static_cast<std::size_t>(c)]);
  std::printf("), %zu looking across a flight left out\n", training.unscored);
  std::printf("\ntraining frames, per frame:\n%s", result.training.to_text().c_str());
  std::printf("\nheld-out worlds (%d, seeds %d..%d), per frame:\n%s", args.held_out,
              args.held_out_seed, args.held_out_seed + args.held_out - 1,
              result.held_out.per_frame.to_text().c_str());
  std::printf("\nheld-out worlds, fused over frames and filtered by the IMU:\n%s",
              result.held_out.fused.to_text().c_str());
}

int run_train_ground_classifier(const TrainArgs& args) {
  if (args.work.empty() || args.output.empty())
    return usage_error("train ground-classifier", "--work and -o are required");
  if (args.held_out_seed <= args.worlds)
    return usage_error("train ground-classifier",
                       fmt::format("the held-out seeds (from {}) overlap the training worlds "
                                   "(1..{})",
                                   args.held_out_seed, args.worlds));
  auto bar = std::make_unique<ProgressBar>("storey train", ProgressBar::terminal_attached());
  semantics::GroundTrainingSet training;
  for (int seed = 1; seed <= args.worlds; ++seed) {
    semantics::LabelledRun run;
    if (!world_frames(args, static_cast<unsigned long long>(seed), *bar, "training", &run))
      return 1;
    training.add(run.frames);
  }
  std::vector<semantics::LabelledRun> held_out(static_cast<std::size_t>(args.held_out));
  for (int i = 0; i < args.held_out; ++i)
    if (!world_frames(args, static_cast<unsigned long long>(args.held_out_seed + i), *bar,
                      "held out", &held_out[static_cast<std::size_t>(i)]))
      return 1;
  bar->update("training the network", 0.0);
  semantics::GroundTrainingOptions options;
  options.hidden = {args.hidden};
  options.iterations = args.iterations;
  const semantics::GroundTrainingResult result = semantics::train_ground_classifier(
      training, held_out, options, semantics::GroundFusionOptions{});
  bar.reset();
  print_training(args, training, result);
  DiagnosticList written;
  if (!result.model.write(args.output, written)) return report(written);
  std::fprintf(stderr, "wrote %s\n", args.output.c_str());
  return 0;
}

}  // namespace

void add_train_commands(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* trainer = app.add_subcommand("train", "Train a classifier on simulated worlds");
  trainer->require_subcommand(1);
  CLI::App* ground = trainer->add_subcommand(
      "ground-classifier",
      "The stairs and ramps classifier: simulate generated worlds, train, measure on held-out "
      "ones");
  ground->add_option("--work", args->work,
                     "directory of the worlds and their runs (kept, and reused)");
  ground->add_option("-o,--output", args->output, "the model file to write (.yml)");
  ground->add_option("--worlds", args->worlds, "training worlds (seeds 1..N)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  ground->add_option("--held-out", args->held_out, "held-out worlds")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  ground->add_option("--held-out-seed", args->held_out_seed, "the first held-out world's seed")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  ground->add_option("--hidden", args->hidden, "neurons of the hidden layer")
      ->check(CLI::Range(2, 1024))
      ->capture_default_str();
  ground->add_option("--iterations", args->iterations, "training iterations")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  commands.push_back({ground, [args] { return run_train_ground_classifier(*args); }});
}

}  // namespace storey::cli
