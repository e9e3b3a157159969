// The glTF loader, shared by the files that hold its steps: model.cpp (the file, nodes and meshes),
// gltf_accessors.cpp, materials.cpp (textures and images too) and animation.cpp.
#pragma once

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/model.hpp"

namespace storey::renderer::detail {

// Turns a parsed tinygltf::Model into a Model; what is wrong goes to the diagnostics.
class Loader {
 public:
  Loader(const tinygltf::Model& gltf, std::string name, DiagnosticList& diagnostics)
      : gltf_(gltf), name_(std::move(name)), diagnostics_(diagnostics) {}

  bool load(const LoadModelOptions& options, Model* out);

 private:
  void error(std::string message) { diagnostics_.error({name_, 0, 0}, std::move(message)); }

  template <typename T>
  bool valid_index(int index, const std::vector<T>& list) const {
    return index >= 0 && index < static_cast<int>(list.size());
  }

  static double number(const tinygltf::Value& v, double fallback) {
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
  }

  // gltf_accessors.cpp. Reads an accessor as floats (normalised integers scaled to 0..1 or
  // -1..1), `components` per element; handles strides and sparse substitution.
  bool read_floats(int index, int components, std::vector<float>* out, const char* what);
  bool read_view(int view_index, std::size_t offset, int component_type, bool normalized,
                 std::size_t count, int components, float* out, const char* what);
  bool read_indices(int index, std::vector<std::uint32_t>* out);

  // materials.cpp.
  void load_textures();
  void load_materials();

  // model.cpp.
  void load_cameras();
  void load_nodes();
  int kind_index(const std::string& kind);
  static Eigen::Matrix4d local_matrix(const Node& n);
  bool walk(int index, int parent, const Eigen::Matrix4d& parent_world, const std::string& kind,
            int depth);
  // Primitives of a mesh, converted once however many nodes use it.
  const std::vector<int>& mesh_primitives(int mesh);
  bool convert_primitive(const tinygltf::Mesh& mesh, int mesh_index, std::size_t k, Primitive* out);

  // animation.cpp.
  void load_animations();

  const tinygltf::Model& gltf_;
  std::string name_;
  DiagnosticList& diagnostics_;
  Model model_;
  std::vector<int> texture_of_gltf_;
  std::vector<int> texcoord_;  // per material: the TEXCOORD set of its base colour texture
  std::vector<bool> visited_;
  std::map<int, std::vector<int>> mesh_cache_;
  struct MergedRange {
    std::size_t first = 0, count = 0;
    std::string kind;
  };
  std::map<std::pair<int, int>, std::vector<MergedRange>> merged_ranges_;  // (mesh, primitive)
};

// tinygltf's image callback (materials.cpp): PNG, JPEG and the other formats OpenCV reads, to
// RGBA8. `model` is the tinygltf::Model being loaded: tinygltf hands an image in a bufferView
// over without checking that the view lies inside its buffer, so that is checked here (its
// buffers and views are read before its images).
bool decode_image(tinygltf::Image* image, int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* model);

}  // namespace storey::renderer::detail
