// Generated worlds for the stairs and ramps classifier (paper 004, section 5): each one a
// corridor on a lower level, a flight of stairs or a ramp up to a higher level, and a path
// `drive` that climbs it and comes back down, with random sizes, materials, clutter and
// sensor noise. The same seed gives the same world and settings.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/egl_context.hpp"
#include "storey/sim/config.hpp"

namespace storey::sim {

struct GroundWorld {
  std::string script;   // a scene script, levels `low` and `high`, path `drive`
  std::string element;  // "stairs" or "ramp": what joins the levels
  SimOptions options;   // the sensors' noise, the camera's mount and the stereo rate drawn too
};

// Odd and even seeds alternate stairs and ramps.
GroundWorld make_ground_world(unsigned long long seed);

// The world of `seed` written to DIRECTORY/world.scene and driven along `drive` into the dataset
// DIRECTORY/run (seeded by `seed`), unless DIRECTORY/run holds one already.
bool ensure_ground_world(unsigned long long seed, const std::filesystem::path& directory,
                         const renderer::EglOptions& egl,
                         const std::function<void(double)>& progress, DiagnosticList& diagnostics);

}  // namespace storey::sim
