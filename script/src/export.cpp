// Export to OBJ, Collada, STL and PLY through assimp (import the .glb from memory, export to a
// blob, write the blob atomically).
#include "storey/script/export.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <memory>

#include "storey/core/file_io.hpp"

namespace storey::script {
namespace {

struct Format {
  const char* extension;
  const char* assimp_id;
};
constexpr Format kFormats[] = {{".obj", "obj"}, {".dae", "collada"}, {".stl", "stlb"}, {".ply", "plyb"}};

void strip_metadata(aiNode* node) {
  delete node->mMetaData;
  node->mMetaData = nullptr;
  for (unsigned i = 0; i < node->mNumChildren; ++i) strip_metadata(node->mChildren[i]);
}

}  // namespace

const std::vector<std::string>& export_extensions() {
  static const std::vector<std::string> extensions = [] {
    std::vector<std::string> out;
    for (const Format& f : kFormats) out.emplace_back(f.extension);
    return out;
  }();
  return extensions;
}

bool export_mesh(const std::string& glb, const std::filesystem::path& path, std::string* error) {
  const std::string ext = path.extension().string();
  const Format* format = nullptr;
  for (const Format& f : kFormats) {
    if (ext == f.extension) format = &f;
  }
  if (format == nullptr) {
    *error = fmt::format("cannot export to '{}': use .obj, .dae, .stl or .ply", ext);
    return false;
  }
  Assimp::Importer importer;
  if (importer.ReadFileFromMemory(glb.data(), glb.size(), aiProcess_ValidateDataStructure, "glb") == nullptr) {
    *error = fmt::format("cannot read the glTF: {}", importer.GetErrorString());
    return false;
  }
  // The node metadata (glTF extras, nested objects) is dropped: assimp 5.2 cannot copy nested
  // metadata when it exports, and none of these formats has a place for it.
  std::unique_ptr<aiScene> scene(importer.GetOrphanedScene());
  strip_metadata(scene->mRootNode);
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), format->assimp_id);
  if (blob == nullptr) {
    *error = fmt::format("export failed: {}", exporter.GetErrorString());
    return false;
  }
  // Secondary blobs (OBJ's material library) are written beside the main file; the main file
  // names them by assimp's placeholder, replaced here with the real file name.
  std::string main(static_cast<const char*>(blob->data), blob->size);
  for (const aiExportDataBlob* extra = blob->next; extra != nullptr; extra = extra->next) {
    const std::string name = extra->name.C_Str();
    std::filesystem::path side = path;
    side.replace_extension("." + name);
    const std::string placeholder = "$blobfile." + name;
    for (std::size_t at = main.find(placeholder); at != std::string::npos; at = main.find(placeholder, at)) {
      main.replace(at, placeholder.size(), side.filename().string());
    }
    if (!write_file_atomically(side, std::string_view(static_cast<const char*>(extra->data), extra->size), error)) {
      return false;
    }
  }
  return write_file_atomically(path, main, error);
}

}  // namespace storey::script
