// libFuzzer harness: the map_server map reader (parse_map) on arbitrary bytes: the YAML before
// the first NUL byte, the image's bytes after it, with a small pixel limit so that a fuzzed
// header cannot ask for much memory.
#include <cstdint>
#include <string>

#include "storey/core/occupancy_grid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\0');
  const std::string yaml = input.substr(0, split);
  const std::string image = split == std::string::npos ? std::string() : input.substr(split + 1);
  storey::MapReadOptions options;
  options.max_pixels = 1 << 20;
  storey::DiagnosticList diagnostics;
  storey::parse_map(
      yaml, "/nonexistent/map.yaml",
      [&](const std::filesystem::path&, std::string*) { return std::optional<std::string>(image); },
      diagnostics, options);
  return 0;
}
