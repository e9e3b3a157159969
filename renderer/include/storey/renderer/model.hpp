// A glTF 2.0 asset loaded for drawing: any glTF, not only storey's. Loading flattens the node
// hierarchy into instances (a primitive drawn with a world matrix), decodes textures to RGBA8,
// and keeps cameras, animations and each node's semantic kind (from storey's node extras).
//
// Lifecycle, as in tinygltf: load_model() parses and validates (errors in a DiagnosticList),
// the Model is plain data, and a Renderer uploads it to the GPU.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storey/core/diagnostic.hpp"

namespace storey::renderer {

struct Texture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // row 0 is the image's top row
  // glTF sampler values (GL enums); 0 where the sampler leaves them to the renderer.
  int min_filter = 0, mag_filter = 0;
  int wrap_s = 10497, wrap_t = 10497;  // REPEAT
};

enum class AlphaMode { kOpaque, kMask, kBlend };

struct Material {
  std::string name;
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();        // linear RGBA factor
  int base_color_texture = -1;                                 // index into Model::textures
  Eigen::Matrix3f uv_transform = Eigen::Matrix3f::Identity();  // KHR_texture_transform
  float metallic = 1.0f, roughness = 1.0f;
  Eigen::Vector3f emissive = Eigen::Vector3f::Zero();
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
  bool unlit = false;  // KHR_materials_unlit
};

// Triangles with interleaved vertices: position (3), normal (3), uv (2), colour (4), and the
// vertex's own kind as Model::kinds index + 1 (0: the instance's kind). Vertices have kinds of
// their own in storey's merged layout, where one mesh holds many elements.
struct Primitive {
  static constexpr int kFloatsPerVertex = 13;
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  int material = -1;  // -1: the glTF default material
  Eigen::AlignedBox3f bounds;
  std::size_t vertex_count() const { return vertices.size() / kFloatsPerVertex; }
};

struct Instance {
  int primitive = 0;
  int node = 0;
  Eigen::Matrix4f world = Eigen::Matrix4f::Identity();
  int kind = 0;  // index into Model::kinds
};

// A node as in the file, with its local transform split into TRS (a matrix is decomposed).
struct Node {
  std::string name;
  int parent = -1;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  int camera = -1;  // index into Model::cameras
  // From storey's extras: the element kind (inherited from the nearest ancestor that has one),
  // whether `navigate start` chose it, and a path's frame rate (0 when not given).
  std::string kind;
  bool start = false;
  double fps = 0.0;
};

struct CameraSpec {
  std::string name;
  bool perspective = true;
  double yfov = 1.0471975511965976;  // radians (60 deg)
  double znear = 0.05, zfar = 1000.0;
  double ymag = 1.0;  // orthographic half height
};

enum class Interpolation { kStep, kLinear, kCubicSpline };
enum class AnimatedPath { kTranslation, kRotation, kScale };

struct AnimationChannel {
  int node = 0;
  AnimatedPath path = AnimatedPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;
  // Per key: 3 or 4 floats; for CUBICSPLINE, in-tangent, value and out-tangent per key.
  std::vector<float> values;
};

struct Animation {
  std::string name;
  std::vector<AnimationChannel> channels;
  double duration = 0.0;  // s, the last key time
};

struct Model {
  std::string source;  // the path it was loaded from, for messages
  std::vector<Node> nodes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Primitive> primitives;
  std::vector<Instance> instances;
  std::vector<CameraSpec> cameras;
  std::vector<Animation> animations;
  std::vector<std::string> kinds;  // kinds[0] is "other" (no kind in the file)
  Eigen::AlignedBox3f bounds;      // of every drawn vertex, in the file's world (y up)
  std::size_t triangle_count() const;
};

struct LoadModelOptions {
  // The glTF scene to load; -1: the file's default scene (or scene 0).
  int scene = -1;
  // Whether URIs may name files (beside the .gltf, or anywhere); false allows only data URIs
  // and the GLB's own buffer, for input that is not trusted.
  bool external_files = true;
  // Whether a URI may name a file outside the model's folder (an absolute path, '..', or a
  // symbolic link that leads out); off, a glTF from elsewhere cannot read /etc/shadow as a
  // texture. URLs (file://, http://, any scheme but data:) are never followed.
  bool allow_outside_uris = false;

  // Limits on input (docs/renderer.md, "Limits on input"): an absurd file is a clear error,
  // found before the memory is allocated, not an out-of-memory or a crash.
  // Deepest nesting of JSON arrays and objects; deeper is refused before the JSON is parsed.
  int max_json_depth = 256;
  // Bytes of vertex and index data decoded in all: accessors as floats or indices, and the
  // vertices and indices drawn. 0: 64 MiB + 64 bytes per byte of input (the file and the
  // external files it reads).
  std::uint64_t max_decoded_bytes = 0;
  // Vertices of all instances together (a mesh's vertices once per node that draws it).
  std::uint64_t max_drawn_vertices = std::uint64_t{1} << 28;
  // Pixels of one image, read from its header before it is decoded (16384: the largest side a
  // GL texture has on common drivers).
  std::uint64_t max_image_pixels = std::uint64_t{16384} * 16384;
  // Pixels of all images together. 0: 64 Mi pixels + 16 per byte of input.
  std::uint64_t max_total_image_pixels = 0;
};

// Loads a .glb or .gltf (by content, not by name) with external, embedded or data-URI buffers
// and images. nullopt with errors in diagnostics for a missing, corrupt or unsupported file
// (e.g. a required extension such as Draco compression).
std::optional<Model> load_model(const std::filesystem::path& path, const LoadModelOptions& options,
                                DiagnosticList& diagnostics);
// The same from bytes already in memory; base_directory resolves relative URIs and name is
// used in messages.
std::optional<Model> load_model_from_memory(std::string_view bytes,
                                            const std::filesystem::path& base_directory,
                                            const std::string& name,
                                            const LoadModelOptions& options,
                                            DiagnosticList& diagnostics);

// A node's world transform at time t of an animation (nullptr: the rest pose).
Eigen::Matrix4d node_world(const Model& model, int node, const Animation* animation = nullptr,
                           double t = 0.0);

}  // namespace storey::renderer
