// Export of a compiled scene to mesh formats for tools that do not read glTF (OBJ, Collada,
// STL, PLY), through assimp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "storey/script/compile.hpp"

namespace storey::script {

// Output formats by file extension: .obj, .dae, .stl, .ply.
const std::vector<std::string>& export_extensions();

// Converts a glTF asset (from compile_scene or read from a .glb) into the format named by the
// path's extension, written atomically; OBJ also writes its .mtl beside it.
bool export_mesh(const std::string& glb, const std::filesystem::path& path, std::string* error);

}  // namespace storey::script
