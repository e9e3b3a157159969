// The glTF encoder, shared by the files that hold its parts: gltf_writer.cpp (the document, its
// nodes and cameras) and gltf_buffers.cpp (meshes, materials, accessors and the binary buffer).
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "build.hpp"
#include "storey/script/compile.hpp"

namespace storey::script::detail {

class GltfEncoder {
 public:
  using Json = nlohmann::ordered_json;

  GltfEncoder(const Scene& scene, const BuiltScene& built, const CompileOptions& options)
      : scene_(scene), built_(built), options_(options) {}

  GltfAsset run();

 private:
  // A glTF node; element nodes keep a pointer to their element and write its extras directly.
  struct NodeRecord {
    std::string name;
    std::optional<std::array<double, 3>> translation;
    std::optional<std::array<double, 4>> rotation;
    std::optional<std::array<double, 3>> scale;
    int mesh = -1;
    int camera = -1;
    std::vector<int> children;
    const Element* element = nullptr;
    Json extras;  // all of the extras without an element; keys added to the element's with one
  };

  // Data is gathered per kind into four blocks (positions, normals, uvs, indices) and one for
  // animation data, each a buffer view; images get one buffer view each.
  struct Block {
    std::string bytes;
    int target = 0;
    int stride = 0;
    int view = -1;
  };
  enum BlockId { kPositions, kNormals, kUvs, kIndices, kAnimation, kBlockCount };

  // The document (gltf_writer.cpp).
  int add_node(NodeRecord node, int parent);
  std::string nodes_json() const;
  void add_levels();
  static NodeRecord element_node(const ElementGeometry& g);
  void add_element_nodes();
  void add_cameras();

  // Meshes, materials and the buffer (gltf_buffers.cpp).
  static void append(std::string& out, const void* data, std::size_t size) {
    out.append(static_cast<const char*>(data), size);
  }
  int accessor(BlockId block, std::size_t offset, int component, std::size_t count,
               const char* type, const std::vector<double>& min = {},
               const std::vector<double>& max = {});
  int material_index(const std::string& id);
  int image_view(const std::string& bytes);
  // Writes one primitive's vertex data (UVs divided by its material's texture size), returns
  // the glTF primitive object.
  Json primitive_json(const Primitive& p);
  // Elements sharing a mesh (see ElementGeometry::mesh) share its glTF mesh.
  int mesh_for(const ElementGeometry& g);
  void add_merged();
  void add_animation(const std::string& name, int node, const std::vector<CameraKey>& keys);
  // Lays the blocks and images out in the buffer and turns block ids into buffer view indices.
  void finish_buffer_views();

  const Scene& scene_;
  const BuiltScene& built_;
  const CompileOptions& options_;
  std::vector<NodeRecord> nodes_;
  Json meshes_ = Json::array(), materials_ = Json::array();
  Json textures_ = Json::array(), images_ = Json::array(), cameras_ = Json::array();
  Json animations_ = Json::array(), accessors_ = Json::array(), buffer_views_ = Json::array();
  std::unordered_map<std::string, int> material_indices_;
  std::unordered_map<std::string, int> level_nodes_;
  std::unordered_map<const std::vector<Primitive>*, int> mesh_indices_;
  std::vector<const std::string*> pending_images_;
  Block blocks_[kBlockCount];
  std::string bin_;
};

}  // namespace storey::script::detail
