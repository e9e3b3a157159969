// libFuzzer harness: checker, interpreter and whole-scene validation on arbitrary bytes, with
// small limits so that a fuzzed loop cannot run for long.
#include <cstdint>
#include <string>

#include "storey/script/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source(reinterpret_cast<const char*>(data), size);
  storey::script::LoadOptions options;
  options.limits.max_elements = 2000;
  options.limits.max_statements = 20000;
  options.limits.max_loop_iterations = 10000;
  options.limits.max_polygon_points = 1000;
  options.limits.max_path_points = 1000;
  options.limits.max_include_depth = 4;
  storey::DiagnosticList diagnostics;
  storey::script::load_scene_from_string(source, "/nonexistent/fuzz.scene", options, diagnostics);
  return 0;
}
