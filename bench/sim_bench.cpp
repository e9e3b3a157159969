// Simulator benchmark: simulated seconds per wall second and the dataset's size, for the example
// worlds' paths, without and with the stereo camera (which the renderer draws). The paper kept
// 1.12 GB of stereo data for its 13-minute run, uncompressed. Never fails on time.
//   sim_bench            all example worlds
//   sim_bench --survey   the test site's 13-minute survey only
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "storey/sim/simulate.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  struct World {
    const char* name;
    const char* file;
    const char* path;
  };
  std::vector<World> worlds = {
      {"test site, survey", "examples/test-site/test-site.scene", "survey"},
      {"two-storey, tour", "examples/two-storey/two-storey.scene", "tour"},
      {"office, patrol", "examples/office/office.scene", "patrol"},
  };
  if (argc > 1 && std::string(argv[1]) == "--survey") worlds.resize(1);
  const fs::path out = fs::temp_directory_path() / "storey_sim_bench";
  fs::create_directories(out);
  std::printf("storey simulate benchmark (laser 10 Hz, IMU 10 Hz, stereo 640x480 at 1 Hz)\n");
  std::printf("%-20s %-8s %10s %9s %10s %12s %10s %9s\n", "world", "camera", "sim_s", "path_m",
              "wall_s", "sim_s/wall_s", "dataset_MB", "frames");
  for (const World& w : worlds) {
    for (bool stereo : {false, true}) {
      storey::sim::SimulateRequest r;
      r.world = fs::path(STOREY_SOURCE_DIR) / w.file;
      r.path = w.path;
      r.output = out / "run";
      r.stereo = stereo;
      storey::sim::SimulateReport report;
      storey::DiagnosticList d;
      if (!storey::sim::simulate(r, &report, d)) {
        std::fputs(d.to_string().c_str(), stderr);
        return 2;
      }
      std::printf("%-20s %-8s %10.1f %9.1f %10.2f %12.1f %10.1f %9zu\n", w.name,
                  stereo ? "stereo" : "none", report.simulated_seconds, report.path_length,
                  report.wall_seconds, report.simulated_seconds / report.wall_seconds,
                  report.bytes / 1e6, report.stereo_frames);
    }
  }
  fs::remove_all(out);
  return 0;
}
