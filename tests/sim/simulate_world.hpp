// A world script simulated in a scratch folder, for the simulator's and the generator's tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include "scratch_path.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/core/file_io.hpp"
#include "storey/sim/simulate.hpp"

namespace storey::sim::test {

struct SimRun {
  bool ok = false;
  DiagnosticList diagnostics;
  std::optional<Dataset> dataset;
  std::filesystem::path dir;
};

// `script` written as world.scene in the scratch folder storey_sim_NAME and driven along `path`;
// the dataset read back where the simulation succeeded. `report`, if given, gets its report.
inline SimRun simulate_world(const std::string& name, const std::string& script,
                             SimOptions settings = {}, bool stereo = false,
                             unsigned long long seed = 1, const std::string& path = "p",
                             SimulateReport* report = nullptr) {
  namespace fs = std::filesystem;
  SimRun run;
  const fs::path base = storey::scratch_path("storey_sim_" + name);
  fs::remove_all(base);
  fs::create_directories(base);
  std::string why;
  EXPECT_TRUE(write_file_atomically(base / "world.scene", script, &why)) << why;
  SimulateRequest r;
  r.world = base / "world.scene";
  r.path = path;
  r.output = base / "run";
  r.seed = seed;
  r.options = settings;
  r.stereo = stereo;
  SimulateReport simulated;
  run.ok = simulate(r, report ? report : &simulated, run.diagnostics);
  run.dir = r.output;
  if (run.ok) run.dataset = read_dataset(r.output, run.diagnostics);
  return run;
}

}  // namespace storey::sim::test
