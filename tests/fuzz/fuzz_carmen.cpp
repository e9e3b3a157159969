// libFuzzer harness: the CARMEN log reader (core/src/dataset.cpp) on arbitrary bytes, plain or
// gzip (told by the first two bytes, as for a file), with small limits so that one input costs
// little; each scan read must have finite pose and time, and ranges that are +inf, 0 or positive.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "storey/core/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  storey::CarmenLimits limits;
  limits.lines.max_line_bytes = 1 << 16;
  limits.lines.max_text_bytes = 8 << 20;
  limits.max_readings = 2000;
  storey::Dataset d;
  storey::DiagnosticList diagnostics;
  storey::parse_carmen_log(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.clf",
                           &d, diagnostics, limits);
  for (const storey::LaserScan& s : d.laser) {
    if (!std::isfinite(s.timestamp) || !std::isfinite(s.odometry.x) || !std::isfinite(s.laser.x) ||
        s.ranges.empty() || s.ranges.size() > limits.max_readings)
      std::abort();
    for (double r : s.ranges)
      if (std::isnan(r) || r < 0.0) std::abort();
  }
  return 0;
}
