// libFuzzer harness: the trajectory files, storey map's trajectory.txt ("timestamp x y theta
// level", read by eval slam and extract) and render's --trajectory ("timestamp x y z yaw pitch
// roll"). The first byte picks the reader, the rest is the file.
#include <cstdint>

#include "fuzz_file.hpp"
#include "storey/core/trajectory.hpp"
#include "storey/renderer/camera.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::filesystem::path file = storey::fuzz::fuzz_file("trajectory.txt", data + 1, size - 1);
  storey::DiagnosticList diagnostics;
  if (data[0] % 2 == 0) {
    std::vector<storey::TimedPose> poses;
    storey::read_trajectory_2d(file, &poses, diagnostics);
  } else {
    const auto keys = storey::renderer::read_trajectory(file.string(), diagnostics);
    if (keys && !keys->empty()) {
      // The frames planned from it stay within the walkthrough's budget.
      storey::renderer::planned_frames(keys->back().time - keys->front().time, 30.0,
                                       storey::renderer::kMaxWalkthroughFrames, {file.string()},
                                       diagnostics);
    }
  }
  return 0;
}
