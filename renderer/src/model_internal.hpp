// The glTF loader, shared by the files that hold its steps: model.cpp (the file, nodes and meshes),
// gltf_files.cpp (external files), gltf_accessors.cpp, materials.cpp (textures and images too)
// and animation.cpp.
#pragma once

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "image_header.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/renderer/model.hpp"

namespace storey::renderer::detail {

// Turns a parsed tinygltf::Model into a Model; what is wrong goes to the diagnostics.
class Loader {
 public:
  Loader(const tinygltf::Model& gltf, std::string name, DiagnosticList& diagnostics)
      : gltf_(gltf), name_(std::move(name)), diagnostics_(diagnostics) {}

  // input_bytes: the file's and its external files' bytes, for the automatic limits.
  bool load(const LoadModelOptions& options, std::uint64_t input_bytes, Model* out);

 private:
  void error(std::string message) { diagnostics_.error({name_, 0, 0}, std::move(message)); }

  template <typename T>
  bool valid_index(int index, const std::vector<T>& list) const {
    return index >= 0 && index < static_cast<int>(list.size());
  }

  static double number(const tinygltf::Value& v, double fallback) {
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
  }

  // gltf_accessors.cpp. An accessor as floats (normalised integers scaled to 0..1 or -1..1),
  // `components` per element, with strides and sparse substitution; decoded once however many
  // primitives use it. nullptr after an error.
  using Floats = std::shared_ptr<const std::vector<float>>;
  Floats floats(int index, int components, const char* what);
  bool read_floats(int index, int components, std::vector<float>* out, const char* what);
  // Where `count` elements of `components` x component_type lie in a buffer view, checked
  // against the view and its buffer (before anything is allocated); nullopt after an error.
  struct ViewSpan {
    const unsigned char* data = nullptr;
    std::size_t stride = 0;  // bytes from one element to the next
    int component_size = 0;  // bytes
  };
  std::optional<ViewSpan> view_span(int view_index, std::size_t offset, int component_type,
                                    std::size_t count, int components, const char* what);
  bool read_indices(int index, std::vector<std::uint32_t>* out);
  // Takes `bytes` from the decoding budget before they are allocated; false with an error
  // naming the limit when they do not fit.
  bool charge(std::uint64_t bytes, const std::string& what);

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
  // Counts accessor_uses_, so that an accessor stays decoded until its last primitive is read.
  void count_accessor_uses();
  // Primitives of a mesh, converted once however many nodes use it.
  const std::vector<int>& mesh_primitives(int mesh);
  bool convert_primitive(const tinygltf::Mesh& mesh, int mesh_index, std::size_t k, Primitive* out);
  // What a converted primitive depends on: meshes whose primitives read the same accessors
  // share one Primitive (mode, material, POSITION, NORMAL, TEXCOORD_n, COLOR_0, indices).
  using PrimitiveKey = std::tuple<int, int, int, int, int, int, int>;
  std::optional<PrimitiveKey> primitive_key(const tinygltf::Mesh& mesh, int mesh_index,
                                            std::size_t k) const;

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
  std::map<PrimitiveKey, int> primitive_cache_;  // -1: converts to nothing
  std::map<int, Floats> accessor_cache_;
  std::map<int, int> accessor_uses_;  // primitives' attribute uses not yet read, per accessor
  std::uint64_t input_bytes_ = 0;
  std::uint64_t decoded_bytes_ = 0, max_decoded_bytes_ = 0;
  std::uint64_t drawn_vertices_ = 0, max_drawn_vertices_ = 0;
  bool over_budget_ = false;  // one error for a budget, then the load stops
  struct MergedRange {
    std::size_t first = 0, count = 0;
    std::string kind;
  };
  std::map<std::pair<int, int>, std::vector<MergedRange>> merged_ranges_;  // (mesh, primitive)
};

// What tinygltf's callbacks share while one file loads: the rules for external files and what
// they read, and the images' pixel budget.
struct LoadContext {
  const tinygltf::Model* gltf = nullptr;  // the model being filled
  std::filesystem::path base;             // the model's folder
  bool external_files = true, allow_outside_uris = false;
  std::uint64_t input_bytes = 0;  // the file's, then each external file's as it is read
  std::uint64_t max_image_pixels = 0, max_total_image_pixels = 0;  // total 0: automatic
  std::uint64_t image_pixels = 0;                                  // decoded so far
  // Refused URIs and unreadable files in storey's words, reported instead of tinygltf's.
  std::vector<std::string> errors;
  void refuse(std::string message);
};

// tinygltf's file system callbacks (gltf_files.cpp), user data a LoadContext: URIs arrive
// percent-decoded; only regular files inside the model's folder (unless allowed) are read, never
// a URL, a directory, a FIFO or a device.
tinygltf::FsCallbacks file_callbacks(LoadContext* context);

// tinygltf's image callback (materials.cpp): PNG, JPEG and WebP to RGBA8, their size checked
// against the pixel budget in the header first. `context` is the file's LoadContext: tinygltf
// hands an image in a bufferView over without checking that the view lies inside its buffer,
// so that is checked here (its buffers and views are read before its images).
bool decode_image(tinygltf::Image* image, int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* context);

}  // namespace storey::renderer::detail
