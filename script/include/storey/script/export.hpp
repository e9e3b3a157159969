// Export of a compiled scene to mesh formats for tools that do not read glTF (OBJ, Collada,
// STL, PLY), through assimp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"

#include "storey/script/compile.hpp"

namespace storey::script {

// Output formats by file extension: .obj, .dae, .stl, .ply.
const std::vector<std::string>& export_extensions();

// Converts a glTF asset (from compile_scene or read from a .glb) into the format named by the
// path's extension, written atomically; OBJ also writes its .mtl beside it.
// Embedded textures are written beside it as NAME_textureN.png; glTF extras are dropped (these
// formats have no place for them). Errors are at `path`: an unknown extension or an asset assimp
// cannot read is the input's, a file that cannot be written the system's (Cause::kIo).
bool export_mesh(const std::string& glb, const std::filesystem::path& path,
                 DiagnosticList& diagnostics);
// The same from a .glb or .gltf file (with its .bin and images).
bool export_gltf_file(const std::filesystem::path& input, const std::filesystem::path& path,
                      DiagnosticList& diagnostics);

}  // namespace storey::script
