// Compiles a two-line scene through the installed storey::script library.
#include <cstdio>

#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

int main() {
  storey::DiagnosticList diagnostics;
  auto scene = storey::script::load_scene_from_string(
      "add level L0 z=0\nadd wall w from=(0,0) to=(3,0)\n", "consumer.scene", {}, diagnostics);
  if (!scene) {
    std::fputs(diagnostics.to_string().c_str(), stderr);
    return 1;
  }
  auto asset = storey::script::compile_scene(*scene, {}, diagnostics);
  if (!asset) return 1;
  const std::string glb = storey::script::encode_glb(*asset);
  std::printf("%zu elements, %zu bytes of glb\n", scene->elements().size(), glb.size());
  return glb.compare(0, 4, "glTF") == 0 ? 0 : 1;
}
