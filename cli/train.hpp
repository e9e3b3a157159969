// storey train ground-classifier: generates worlds (storey/sim/ground_worlds.hpp), drives the
// simulated robot through each, and trains the stairs and ramps classifier on their stereo
// frames; the held-out worlds measure it, per frame and fused.
#pragma once

#include <string>

#include "storey/renderer/egl_context.hpp"

namespace storey::cli {

struct TrainRequest {
  std::string work;    // where the worlds and their runs are kept (reused when there)
  std::string output;  // the model file
  int worlds = 148;    // training worlds, seeds 1..worlds
  int held_out = 16;   // held-out worlds, seeds held_out_seed..
  int held_out_seed = 1001;
  int hidden = 48;
  int iterations = 2000;
  renderer::EglOptions egl;
};

int run_train_ground_classifier(const TrainRequest& request);

}  // namespace storey::cli
