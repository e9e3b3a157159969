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
// path's extension. OBJ also writes its .mtl beside it, and OBJ and Collada the embedded
// textures as NAME_textureN.png (STL and PLY have no textures: none is written). The files are
// written together or not at all (write_files_atomically), and none may be one of `inputs` (the
// files the asset was made from). glTF extras are dropped (these formats have no place for
// them). Errors are at `path`: an unknown extension, an asset assimp cannot read or an output
// that is an input are the input's, a file that cannot be written the system's (Cause::kIo).
bool export_mesh(const std::string& glb, const std::filesystem::path& path,
                 DiagnosticList& diagnostics,
                 const std::vector<std::filesystem::path>& inputs = {});
// The same from a .glb or .gltf file (with its .bin and images), which is among the inputs.
bool export_gltf_file(const std::filesystem::path& input, const std::filesystem::path& path,
                      DiagnosticList& diagnostics);

}  // namespace storey::script
