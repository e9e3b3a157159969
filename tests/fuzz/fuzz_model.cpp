// libFuzzer harness: a scene's `add model` file through assimp, as the compiler reads it (the
// element builder: import, materials, the mesh under the model's pose). The first byte picks
// the format by the file's extension, the rest is the file. Not run in CI: within seconds it
// finds assimp 5.2's own defects (its PLY reader loops forever on a mutated ASCII PLY, its
// importers leak), which only assimp can fix; PLY is left out so that the others get explored.
// Run with -detect_leaks=0.
#include <cstdint>
#include <string>

#include "build.hpp"
#include "fuzz_file.hpp"
#include "storey/script/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {"obj", "stl", "off", "dae", "gltf", "glb"};
  const std::string name =
      std::string("model.") + kExtensions[data[0] % (sizeof kExtensions / sizeof *kExtensions)];
  const std::filesystem::path file = storey::fuzz::fuzz_file(name, data + 1, size - 1);
  const std::string script = "add model m file=\"" + name + "\" at=(0, 0)\n";
  storey::DiagnosticList diagnostics;
  const auto scene = storey::script::load_scene_from_string(
      script, (file.parent_path() / "fuzz.scene").string(), {}, diagnostics);
  if (!scene) return 0;
  storey::script::detail::BuiltScene built;
  storey::script::detail::build_scene(*scene, &built, diagnostics);
  return 0;
}
