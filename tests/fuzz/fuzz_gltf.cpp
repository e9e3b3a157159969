// libFuzzer harness: the renderer's glTF loader (tinygltf, then storey's accessor, image and
// node checks) on arbitrary bytes, as JSON or GLB; external files are refused.
#include <cstdint>
#include <string_view>

#include "storey/renderer/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  storey::renderer::LoadModelOptions options;
  options.external_files = false;
  storey::DiagnosticList diagnostics;
  storey::renderer::load_model_from_memory(
      std::string_view(reinterpret_cast<const char*>(data), size), "/nonexistent", "fuzz.gltf",
      options, diagnostics);
  return 0;
}
