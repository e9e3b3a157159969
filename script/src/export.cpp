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

#include "regular_file_system.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/output_safety.hpp"

namespace storey::script {
namespace {

using detail::RegularFileSystem;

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

using OutputFiles = std::vector<std::pair<std::filesystem::path, std::string>>;

// Embedded textures become files beside the output (NAME_texture0.png, ...), and materials name
// those files: OBJ and Collada refer to textures by file name. STL and PLY have no materials, so
// their textures are dropped.
void move_textures_out(aiScene* scene, const std::filesystem::path& path, bool keep,
                       OutputFiles* files) {
  std::vector<std::string> names(scene->mNumTextures);
  for (unsigned i = 0; keep && i < scene->mNumTextures; ++i) {
    const aiTexture* texture = scene->mTextures[i];
    if (texture->mHeight != 0) continue;  // only compressed (PNG/JPEG) images come from glTF
    std::string hint = texture->achFormatHint;
    if (hint.empty() || hint == "jpeg") hint = hint.empty() ? "png" : "jpg";
    names[i] = fmt::format("{}_texture{}.{}", path.stem().string(), i, hint);
    files->emplace_back(
        path.parent_path() / names[i],
        std::string(reinterpret_cast<const char*>(texture->pcData), texture->mWidth));
  }
  for (unsigned m = 0; keep && m < scene->mNumMaterials; ++m) {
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
                  const std::filesystem::path& path,
                  const std::vector<std::filesystem::path>& inputs, DiagnosticList& diagnostics) {
  const SourceLocation at{path.string(), 0, 0};
  // The node metadata (glTF extras, nested objects) is dropped: assimp 5.2 cannot copy nested
  // metadata when it exports, and none of these formats has a place for it.
  std::unique_ptr<aiScene> scene(importer.GetOrphanedScene());
  strip_metadata(scene->mRootNode);
  OutputFiles files;
  const std::string id = format.assimp_id;
  move_textures_out(scene.get(), path, id == "obj" || id == "collada", &files);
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
    for (std::size_t place = main.find(placeholder); place != std::string::npos;
         place = main.find(placeholder, place)) {
      main.replace(place, placeholder.size(), side.filename().string());
    }
    files.emplace_back(side, std::string(static_cast<const char*>(extra->data), extra->size));
  }
  files.emplace_back(path, std::move(main));  // the main file last: it names the others
  for (const auto& [file, bytes] : files) {
    if (const auto input = input_destroyed_by(file, OutputKind::kFile, inputs)) {
      diagnostics.error(at, fmt::format("would write '{}' over the input '{}' (storey never "
                                        "writes over its input: choose another output)",
                                        file.string(), input->string()));
      return false;
    }
  }
  std::string why;
  if (write_files_atomically(files, &why)) return true;
  diagnostics.io_error(at, why);
  return false;
}

}  // namespace

bool export_mesh(const std::string& glb, const std::filesystem::path& path,
                 DiagnosticList& diagnostics, const std::vector<std::filesystem::path>& inputs) {
  const Format* format = format_of(path, diagnostics);
  if (format == nullptr) return false;
  Assimp::Importer importer;
  if (importer.ReadFileFromMemory(glb.data(), glb.size(), aiProcess_ValidateDataStructure, "glb") ==
      nullptr) {
    diagnostics.error({path.string(), 0, 0},
                      fmt::format("cannot read the glTF: {}", importer.GetErrorString()));
    return false;
  }
  return export_scene(importer, *format, path, inputs, diagnostics);
}

bool export_gltf_file(const std::filesystem::path& input, const std::filesystem::path& path,
                      DiagnosticList& diagnostics) {
  const Format* format = format_of(path, diagnostics);
  if (format == nullptr) return false;
  Assimp::Importer importer;
  // Only regular files are opened (a FIFO would never end), and the files read are the inputs.
  auto* files = new RegularFileSystem;
  importer.SetIOHandler(files);  // the importer owns it
  if (importer.ReadFile(input.string(), aiProcess_ValidateDataStructure) == nullptr) {
    diagnostics.error(
        {path.string(), 0, 0},
        fmt::format("cannot read '{}': {}", input.string(),
                    files->refused().empty() ? importer.GetErrorString() : files->refused()));
    return false;
  }
  std::vector<std::filesystem::path> inputs = files->opened();
  inputs.push_back(input);
  return export_scene(importer, *format, path, inputs, diagnostics);
}

}  // namespace storey::script
