// libFuzzer harness: the whole compiler (element library, tessellation, glTF writer) on
// arbitrary scripts that load, with small limits. Slower per input than the other harnesses
// (textures are synthesised).
#include <cstdint>
#include <string>

#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string source(reinterpret_cast<const char*>(data), size);
  storey::script::LoadOptions options;
  options.limits.max_elements = 200;
  options.limits.max_statements = 2000;
  options.limits.max_loop_iterations = 200;
  options.limits.max_polygon_points = 200;
  options.limits.max_path_points = 200;
  options.limits.max_include_depth = 2;
  storey::DiagnosticList diagnostics;
  auto scene = storey::script::load_scene_from_string(source, "/nonexistent/fuzz.scene", options,
                                                      diagnostics);
  if (!scene) return 0;
  for (auto layout : {storey::script::GltfLayout::kElements, storey::script::GltfLayout::kMerged}) {
    storey::script::CompileOptions compile;
    compile.layout = layout;
    auto asset = storey::script::compile_scene(*scene, compile, diagnostics);
    if (asset) storey::script::encode_glb(*asset);
  }
  return 0;
}
