// Export to OBJ, Collada, STL and PLY through assimp (import the .glb from memory, export to a
// blob, write the blob atomically).
#include "storey/script/export.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>

#include <cstdlib>
#include <memory>

#include "storey/core/file_io.hpp"

namespace storey::script {
namespace {

struct Format {
  const char* extension;
  const char* assimp_id;
};
constexpr Format kFormats[] = {
    {".obj", "obj"}, {".dae", "collada"}, {".stl", "stlb"}, {".ply", "plyb"}};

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

namespace {

// Embedded textures become files beside the output (NAME_texture0.png, ...), and materials name
// those files: OBJ, Collada and the others refer to textures by file name.
bool write_textures(aiScene* scene, const std::filesystem::path& path,
                    DiagnosticList& diagnostics) {
  std::vector<std::string> names(scene->mNumTextures);
  for (unsigned i = 0; i < scene->mNumTextures; ++i) {
    const aiTexture* texture = scene->mTextures[i];
    if (texture->mHeight != 0) continue;  // only compressed (PNG/JPEG) images come from glTF
    std::string hint = texture->achFormatHint;
    if (hint.empty() || hint == "jpeg") hint = hint.empty() ? "png" : "jpg";
    names[i] = fmt::format("{}_texture{}.{}", path.stem().string(), i, hint);
    const std::string_view bytes(reinterpret_cast<const char*>(texture->pcData), texture->mWidth);
    std::string why;
    if (!write_file_atomically(path.parent_path() / names[i], bytes, &why)) {
      diagnostics.io_error({path.string(), 0, 0}, why);
      return false;
    }
  }
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) {
    aiMaterial* material = scene->mMaterials[m];
    for (aiTextureType type : {aiTextureType_DIFFUSE, aiTextureType_BASE_COLOR}) {
      aiString file;
      if (material->GetTexture(type, 0, &file) != AI_SUCCESS || file.length < 2 ||
          file.data[0] != '*')
        continue;
      const unsigned index = static_cast<unsigned>(std::atoi(file.data + 1));
      if (index >= names.size() || names[index].empty()) continue;
      const aiString replacement(names[index]);
      material->AddProperty(&replacement, AI_MATKEY_TEXTURE(type, 0));
    }
  }
  // The images now live in files; exporters must not try to embed or rename them again.
  for (unsigned i = 0; i < scene->mNumTextures; ++i) delete scene->mTextures[i];
  delete[] scene->mTextures;
  scene->mTextures = nullptr;
  scene->mNumTextures = 0;
  return true;
}

const Format* format_of(const std::filesystem::path& path, DiagnosticList& diagnostics) {
  const std::string ext = path.extension().string();
  for (const Format& f : kFormats) {
    if (ext == f.extension) return &f;
  }
  diagnostics.error({path.string(), 0, 0},
                    fmt::format("cannot export to '{}': use .obj, .dae, .stl or .ply", ext));
  return nullptr;
}

bool export_scene(Assimp::Importer& importer, const Format& format,
                  const std::filesystem::path& path, DiagnosticList& diagnostics) {
  const SourceLocation at{path.string(), 0, 0};
  std::string why;
  // The node metadata (glTF extras, nested objects) is dropped: assimp 5.2 cannot copy nested
  // metadata when it exports, and none of these formats has a place for it.
  std::unique_ptr<aiScene> scene(importer.GetOrphanedScene());
  strip_metadata(scene->mRootNode);
  if (!write_textures(scene.get(), path, diagnostics)) return false;
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), format.assimp_id);
  if (blob == nullptr) {
    diagnostics.error(at, fmt::format("export failed: {}", exporter.GetErrorString()));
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
    for (std::size_t at = main.find(placeholder); at != std::string::npos;
         at = main.find(placeholder, at)) {
      main.replace(at, placeholder.size(), side.filename().string());
    }
    if (!write_file_atomically(
            side, std::string_view(static_cast<const char*>(extra->data), extra->size), &why)) {
      diagnostics.io_error(at, why);
      return false;
    }
  }
  if (write_file_atomically(path, main, &why)) return true;
  diagnostics.io_error(at, why);
  return false;
}

}  // namespace

bool export_mesh(const std::string& glb, const std::filesystem::path& path,
                 DiagnosticList& diagnostics) {
  const Format* format = format_of(path, diagnostics);
  if (format == nullptr) return false;
  Assimp::Importer importer;
  if (importer.ReadFileFromMemory(glb.data(), glb.size(), aiProcess_ValidateDataStructure, "glb") ==
      nullptr) {
    diagnostics.error({path.string(), 0, 0},
                      fmt::format("cannot read the glTF: {}", importer.GetErrorString()));
    return false;
  }
  return export_scene(importer, *format, path, diagnostics);
}

bool export_gltf_file(const std::filesystem::path& input, const std::filesystem::path& path,
                      DiagnosticList& diagnostics) {
  const Format* format = format_of(path, diagnostics);
  if (format == nullptr) return false;
  Assimp::Importer importer;
  if (importer.ReadFile(input.string(), aiProcess_ValidateDataStructure) == nullptr) {
    diagnostics.error({path.string(), 0, 0}, fmt::format("cannot read '{}': {}", input.string(),
                                                         importer.GetErrorString()));
    return false;
  }
  return export_scene(importer, *format, path, diagnostics);
}

}  // namespace storey::script
