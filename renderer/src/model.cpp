#include "storey/renderer/model.hpp"

#include <fmt/format.h>
#include <tiny_gltf.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "storey/core/file_io.hpp"

namespace storey::renderer {
namespace {

using Eigen::Matrix4d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// Extensions the renderer draws; any other in extensionsRequired is an error.
const std::set<std::string>& supported_extensions() {
  static const std::set<std::string> names = {"KHR_materials_unlit", "KHR_texture_transform",
                                              "KHR_mesh_quantization",
                                              "KHR_materials_emissive_strength"};
  return names;
}

class Loader {
 public:
  Loader(const tinygltf::Model& gltf, std::string name, DiagnosticList& diagnostics)
      : gltf_(gltf), name_(std::move(name)), diagnostics_(diagnostics) {}

  bool load(const LoadModelOptions& options, Model* out) {
    model_.source = name_;
    for (const std::string& ext : gltf_.extensionsRequired) {
      if (supported_extensions().count(ext)) continue;
      if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression")
        error(
            fmt::format("required extension {} (compressed meshes) is not supported; "
                        "decompress the file first (e.g. gltf-transform copy)",
                        ext));
      else
        error(fmt::format("required extension {} is not supported", ext));
    }
    if (diagnostics_.has_errors()) return false;
    model_.kinds.push_back("other");
    load_textures();
    load_materials();
    load_cameras();
    load_nodes();
    if (diagnostics_.has_errors()) return false;
    int scene = options.scene >= 0 ? options.scene : std::max(gltf_.defaultScene, 0);
    if (!gltf_.scenes.empty()) {
      if (scene >= static_cast<int>(gltf_.scenes.size())) {
        error(fmt::format("scene {} does not exist (the file has {})", scene, gltf_.scenes.size()));
        return false;
      }
      for (int root : gltf_.scenes[static_cast<std::size_t>(scene)].nodes)
        if (!walk(root, -1, Matrix4d::Identity(), "", 0)) return false;
    } else {
      // No scenes: every root node is drawn.
      for (std::size_t i = 0; i < gltf_.nodes.size(); ++i)
        if (model_.nodes[i].parent < 0 && !visited_[i])
          if (!walk(static_cast<int>(i), -1, Matrix4d::Identity(), "", 0)) return false;
    }
    load_animations();
    if (diagnostics_.has_errors()) return false;
    *out = std::move(model_);
    return true;
  }

 private:
  void error(std::string message) { diagnostics_.error({name_, 0, 0}, std::move(message)); }

  template <typename T>
  bool valid_index(int index, const std::vector<T>& list) const {
    return index >= 0 && index < static_cast<int>(list.size());
  }

  // Reads an accessor as floats (normalised integers scaled to 0..1 or -1..1), `components`
  // per element; handles strides and sparse substitution.
  bool read_floats(int index, int components, std::vector<float>* out, const char* what) {
    if (!valid_index(index, gltf_.accessors)) {
      error(fmt::format("{}: accessor {} does not exist", what, index));
      return false;
    }
    const tinygltf::Accessor& a = gltf_.accessors[static_cast<std::size_t>(index)];
    const int have = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    if (have != components) {
      error(fmt::format("{}: accessor {} has {} components, expected {}", what, index, have,
                        components));
      return false;
    }
    // Counts are checked against the data before anything is allocated: an accessor cannot
    // have more elements than its buffer view has bytes, and one without a view (all zeros,
    // perhaps made sparse) is limited.
    constexpr std::size_t kMaxElementsWithoutData = std::size_t{1} << 24;
    if (a.bufferView >= 0) {
      const int buffer = valid_index(a.bufferView, gltf_.bufferViews)
                             ? gltf_.bufferViews[static_cast<std::size_t>(a.bufferView)].buffer
                             : -1;
      if (!valid_index(buffer, gltf_.buffers) ||
          a.count > gltf_.buffers[static_cast<std::size_t>(buffer)].data.size()) {
        error(fmt::format("{}: accessor {} has more elements than its buffer view holds", what,
                          index));
        return false;
      }
    } else if (a.count > kMaxElementsWithoutData) {
      error(fmt::format("{}: accessor {} has {} elements and no data", what, index, a.count));
      return false;
    }
    if (a.sparse.isSparse &&
        (a.sparse.count < 0 || static_cast<std::size_t>(a.sparse.count) > a.count)) {
      error(fmt::format("{}: accessor {} has a bad sparse count", what, index));
      return false;
    }
    out->assign(a.count * static_cast<std::size_t>(components), 0.0f);
    if (a.bufferView >= 0 && !read_view(a.bufferView, a.byteOffset, a.componentType, a.normalized,
                                        a.count, components, out->data(), what))
      return false;
    if (a.sparse.isSparse) {
      std::vector<float> idx(static_cast<std::size_t>(a.sparse.count));
      std::vector<float> values(static_cast<std::size_t>(a.sparse.count) *
                                static_cast<std::size_t>(components));
      if (!read_view(a.sparse.indices.bufferView, a.sparse.indices.byteOffset,
                     a.sparse.indices.componentType, false,
                     static_cast<std::size_t>(a.sparse.count), 1, idx.data(), what) ||
          !read_view(a.sparse.values.bufferView, a.sparse.values.byteOffset, a.componentType,
                     a.normalized, static_cast<std::size_t>(a.sparse.count), components,
                     values.data(), what))
        return false;
      for (std::size_t i = 0; i < idx.size(); ++i) {
        const auto target = static_cast<std::size_t>(idx[i]);
        if (target >= a.count) {
          error(fmt::format("{}: sparse index {} outside accessor {}", what, target, index));
          return false;
        }
        for (int c = 0; c < components; ++c)
          (*out)[target * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] =
              values[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)];
      }
    }
    return true;
  }

  bool read_view(int view_index, std::size_t offset, int component_type, bool normalized,
                 std::size_t count, int components, float* out, const char* what) {
    if (!valid_index(view_index, gltf_.bufferViews)) {
      error(fmt::format("{}: buffer view {} does not exist", what, view_index));
      return false;
    }
    const tinygltf::BufferView& view = gltf_.bufferViews[static_cast<std::size_t>(view_index)];
    if (!valid_index(view.buffer, gltf_.buffers)) {
      error(fmt::format("{}: buffer {} does not exist", what, view.buffer));
      return false;
    }
    const std::vector<unsigned char>& data =
        gltf_.buffers[static_cast<std::size_t>(view.buffer)].data;
    const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(component_type));
    if (size <= 0) {
      error(fmt::format("{}: unknown component type {}", what, component_type));
      return false;
    }
    const std::size_t element =
        static_cast<std::size_t>(size) * static_cast<std::size_t>(components);
    const std::size_t stride = view.byteStride ? view.byteStride : element;
    if (view.byteOffset > data.size() || offset > data.size() ||
        (count > 0 && count - 1 > data.size() / stride)) {  // before sums can overflow
      error(fmt::format("{}: accessor data runs past the end of buffer view {}", what, view_index));
      return false;
    }
    const std::size_t begin = view.byteOffset + offset;
    const std::size_t needed = count == 0 ? 0 : stride * (count - 1) + element;
    if (begin + needed > view.byteOffset + view.byteLength || begin + needed > data.size()) {
      error(fmt::format("{}: accessor data runs past the end of buffer view {}", what, view_index));
      return false;
    }
    const unsigned char* base = data.data() + begin;
    for (std::size_t i = 0; i < count; ++i) {
      const unsigned char* p = base + i * stride;
      for (int c = 0; c < components; ++c) {
        const unsigned char* q = p + static_cast<std::size_t>(c * size);
        float v = 0.0f;
        switch (component_type) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT:
            std::memcpy(&v, q, 4);
            break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            v = normalized ? *q / 255.0f : static_cast<float>(*q);
            break;
          case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const auto s = static_cast<std::int8_t>(*q);
            v = normalized ? std::max(s / 127.0f, -1.0f) : static_cast<float>(s);
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            std::uint16_t s;
            std::memcpy(&s, q, 2);
            v = normalized ? s / 65535.0f : static_cast<float>(s);
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_SHORT: {
            std::int16_t s;
            std::memcpy(&s, q, 2);
            v = normalized ? std::max(s / 32767.0f, -1.0f) : static_cast<float>(s);
            break;
          }
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            std::uint32_t s;
            std::memcpy(&s, q, 4);
            v = static_cast<float>(s);
            break;
          }
          default:
            error(fmt::format("{}: component type {} is not allowed here", what, component_type));
            return false;
        }
        out[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] = v;
      }
    }
    return true;
  }

  bool read_indices(int index, std::vector<std::uint32_t>* out) {
    if (!valid_index(index, gltf_.accessors)) {
      error(fmt::format("indices: accessor {} does not exist", index));
      return false;
    }
    const tinygltf::Accessor& a = gltf_.accessors[static_cast<std::size_t>(index)];
    if (a.sparse.isSparse || a.bufferView < 0) {
      // Rare for indices; read through the float path only when values stay exact.
      std::vector<float> f;
      if (!read_floats(index, 1, &f, "indices")) return false;
      out->assign(f.begin(), f.end());
      return true;
    }
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      error(fmt::format("indices: accessor {} is not of an unsigned integer type", index));
      return false;
    }
    const tinygltf::BufferView& view = gltf_.bufferViews[static_cast<std::size_t>(
        valid_index(a.bufferView, gltf_.bufferViews) ? a.bufferView : 0)];
    if (!valid_index(a.bufferView, gltf_.bufferViews) || !valid_index(view.buffer, gltf_.buffers)) {
      error(fmt::format("indices: accessor {} has no valid buffer view", index));
      return false;
    }
    const std::vector<unsigned char>& data =
        gltf_.buffers[static_cast<std::size_t>(view.buffer)].data;
    const int size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    const std::size_t stride = view.byteStride ? view.byteStride : static_cast<std::size_t>(size);
    if (view.byteOffset > data.size() || a.byteOffset > data.size() ||
        (a.count > 0 && a.count - 1 > data.size() / stride)) {  // before sums can overflow
      error(fmt::format("indices: accessor {} runs past the end of its buffer view", index));
      return false;
    }
    const std::size_t begin = view.byteOffset + a.byteOffset;
    const std::size_t needed =
        a.count == 0 ? 0 : stride * (a.count - 1) + static_cast<std::size_t>(size);
    if (begin + needed > view.byteOffset + view.byteLength || begin + needed > data.size()) {
      error(fmt::format("indices: accessor {} runs past the end of its buffer view", index));
      return false;
    }
    out->resize(a.count);
    for (std::size_t i = 0; i < a.count; ++i) {
      const unsigned char* q = data.data() + begin + i * stride;
      std::uint32_t v = 0;
      if (size == 1) v = *q;
      if (size == 2) {
        std::uint16_t s;
        std::memcpy(&s, q, 2);
        v = s;
      }
      if (size == 4) std::memcpy(&v, q, 4);
      (*out)[i] = v;
    }
    return true;
  }

  void load_textures() {
    texture_of_gltf_.assign(gltf_.textures.size(), -1);
    for (std::size_t i = 0; i < gltf_.textures.size(); ++i) {
      const tinygltf::Texture& t = gltf_.textures[i];
      if (!valid_index(t.source, gltf_.images)) continue;  // e.g. only an extension's source
      const tinygltf::Image& image = gltf_.images[static_cast<std::size_t>(t.source)];
      if (image.width <= 0 || image.height <= 0 || image.image.empty()) {
        error(fmt::format("image {} ('{}') has no pixels: it could not be read or decoded",
                          t.source, image.uri.empty() ? image.name : image.uri));
        continue;
      }
      Texture out;
      out.width = image.width;
      out.height = image.height;
      const std::size_t pixels =
          static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
      const int comps = image.component;
      const int bytes = image.bits == 16 ? 2 : 1;
      if (comps < 1 || comps > 4 ||
          image.image.size() < pixels * static_cast<std::size_t>(comps * bytes)) {
        error(fmt::format("image {} has an unexpected layout", t.source));
        continue;
      }
      out.rgba.resize(pixels * 4);
      for (std::size_t p = 0; p < pixels; ++p) {
        std::uint8_t c[4] = {0, 0, 0, 255};
        for (int k = 0; k < comps; ++k) {
          // 16-bit channels are little-endian as decoded: the high byte is the second.
          const std::size_t at =
              (p * static_cast<std::size_t>(comps) + static_cast<std::size_t>(k)) *
              static_cast<std::size_t>(bytes);
          c[k] = image.image[at + static_cast<std::size_t>(bytes - 1)];
        }
        if (comps == 1 || comps == 2) {  // grey, grey + alpha
          const std::uint8_t alpha = comps == 2 ? c[1] : 255;
          c[1] = c[2] = c[0];
          c[3] = alpha;
        }
        std::memcpy(&out.rgba[p * 4], c, 4);
      }
      if (valid_index(t.sampler, gltf_.samplers)) {
        const tinygltf::Sampler& s = gltf_.samplers[static_cast<std::size_t>(t.sampler)];
        out.min_filter = std::max(s.minFilter, 0);
        out.mag_filter = std::max(s.magFilter, 0);
        out.wrap_s = s.wrapS;
        out.wrap_t = s.wrapT;
      }
      texture_of_gltf_[i] = static_cast<int>(model_.textures.size());
      model_.textures.push_back(std::move(out));
    }
  }

  static double number(const tinygltf::Value& v, double fallback) {
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
  }

  void load_materials() {
    for (const tinygltf::Material& m : gltf_.materials) {
      Material out;
      out.name = m.name;
      const auto& pbr = m.pbrMetallicRoughness;
      for (std::size_t k = 0; k < 4 && k < pbr.baseColorFactor.size(); ++k)
        out.base_color[static_cast<Eigen::Index>(k)] = static_cast<float>(pbr.baseColorFactor[k]);
      out.metallic = static_cast<float>(pbr.metallicFactor);
      out.roughness = static_cast<float>(pbr.roughnessFactor);
      for (std::size_t k = 0; k < 3 && k < m.emissiveFactor.size(); ++k)
        out.emissive[static_cast<Eigen::Index>(k)] = static_cast<float>(m.emissiveFactor[k]);
      if (auto it = m.extensions.find("KHR_materials_emissive_strength"); it != m.extensions.end())
        if (it->second.Has("emissiveStrength"))
          out.emissive *= static_cast<float>(number(it->second.Get("emissiveStrength"), 1.0));
      const int texture = pbr.baseColorTexture.index;
      if (texture >= 0) {
        if (!valid_index(texture, gltf_.textures)) {
          error(fmt::format("material '{}': texture {} does not exist", m.name, texture));
        } else {
          out.base_color_texture = texture_of_gltf_[static_cast<std::size_t>(texture)];
        }
        texcoord_.push_back(pbr.baseColorTexture.texCoord);
        const auto it = pbr.baseColorTexture.extensions.find("KHR_texture_transform");
        if (it != pbr.baseColorTexture.extensions.end()) {
          const tinygltf::Value& x = it->second;
          Eigen::Vector2f offset(0, 0), scale(1, 1);
          float rotation = 0.0f;
          if (x.Has("offset") && x.Get("offset").ArrayLen() == 2)
            offset = {static_cast<float>(number(x.Get("offset").Get(0), 0)),
                      static_cast<float>(number(x.Get("offset").Get(1), 0))};
          if (x.Has("scale") && x.Get("scale").ArrayLen() == 2)
            scale = {static_cast<float>(number(x.Get("scale").Get(0), 1)),
                     static_cast<float>(number(x.Get("scale").Get(1), 1))};
          if (x.Has("rotation")) rotation = static_cast<float>(number(x.Get("rotation"), 0));
          if (x.Has("texCoord")) texcoord_.back() = static_cast<int>(number(x.Get("texCoord"), 0));
          Eigen::Matrix3f t = Eigen::Matrix3f::Identity(), r = t, s = t;
          t(0, 2) = offset.x();
          t(1, 2) = offset.y();
          r << std::cos(rotation), std::sin(rotation), 0, -std::sin(rotation), std::cos(rotation),
              0, 0, 0, 1;
          s(0, 0) = scale.x();
          s(1, 1) = scale.y();
          out.uv_transform = t * r * s;
        }
      } else {
        texcoord_.push_back(0);
      }
      if (m.alphaMode == "MASK") out.alpha_mode = AlphaMode::kMask;
      if (m.alphaMode == "BLEND") out.alpha_mode = AlphaMode::kBlend;
      out.alpha_cutoff = static_cast<float>(m.alphaCutoff);
      out.double_sided = m.doubleSided;
      out.unlit = m.extensions.count("KHR_materials_unlit") > 0;
      model_.materials.push_back(std::move(out));
    }
  }

  void load_cameras() {
    for (const tinygltf::Camera& c : gltf_.cameras) {
      CameraSpec out;
      out.name = c.name;
      if (c.type == "orthographic") {
        out.perspective = false;
        out.ymag = c.orthographic.ymag;
        out.znear = c.orthographic.znear;
        out.zfar = c.orthographic.zfar;
      } else {
        out.yfov = c.perspective.yfov;
        out.znear = c.perspective.znear;
        out.zfar = c.perspective.zfar > 0 ? c.perspective.zfar : 1e4;
      }
      model_.cameras.push_back(out);
    }
  }

  void load_nodes() {
    model_.nodes.resize(gltf_.nodes.size());
    visited_.assign(gltf_.nodes.size(), false);
    for (std::size_t i = 0; i < gltf_.nodes.size(); ++i) {
      const tinygltf::Node& n = gltf_.nodes[i];
      Node& out = model_.nodes[i];
      out.name = n.name;
      for (int child : n.children) {
        if (!valid_index(child, gltf_.nodes)) {
          error(fmt::format("node {}: child {} does not exist", i, child));
          continue;
        }
        if (model_.nodes[static_cast<std::size_t>(child)].parent >= 0) {
          error(fmt::format("node {} has two parents", child));
          continue;
        }
        model_.nodes[static_cast<std::size_t>(child)].parent = static_cast<int>(i);
      }
      if (n.matrix.size() == 16) {
        Matrix4d m;
        for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = n.matrix[static_cast<std::size_t>(k)];
        const Eigen::Affine3d a(m);
        Eigen::Matrix3d rotation, scaling;
        a.computeRotationScaling(&rotation, &scaling);
        out.translation = a.translation();
        out.rotation = Quaterniond(rotation);
        out.scale = scaling.diagonal();
      } else {
        if (n.translation.size() == 3)
          out.translation = {n.translation[0], n.translation[1], n.translation[2]};
        if (n.rotation.size() == 4)
          out.rotation =
              Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized();
        if (n.scale.size() == 3) out.scale = {n.scale[0], n.scale[1], n.scale[2]};
      }
      if (n.camera >= 0) {
        if (valid_index(n.camera, gltf_.cameras))
          out.camera = n.camera;
        else
          error(fmt::format("node {}: camera {} does not exist", i, n.camera));
      }
      if (n.extras.IsObject()) {
        if (n.extras.Has("kind") && n.extras.Get("kind").IsString())
          out.kind = n.extras.Get("kind").Get<std::string>();
        if (n.extras.Has("start") && n.extras.Get("start").IsBool())
          out.start = n.extras.Get("start").Get<bool>();
        if (n.extras.Has("merged_ranges") && n.extras.Get("merged_ranges").IsArray() &&
            !out.kind.empty()) {
          const tinygltf::Value& ranges = n.extras.Get("merged_ranges");
          for (std::size_t r = 0; r < ranges.ArrayLen(); ++r) {
            const tinygltf::Value& v = ranges.Get(static_cast<int>(r));
            if (!v.IsObject()) continue;
            const double mesh = number(v.Get("mesh"), -1), prim = number(v.Get("primitive"), -1);
            const double first = number(v.Get("first_index"), -1);
            const double count = number(v.Get("index_count"), -1);
            if (mesh < 0 || prim < 0 || first < 0 || count < 0) continue;
            merged_ranges_[{static_cast<int>(mesh), static_cast<int>(prim)}].push_back(
                {static_cast<std::size_t>(first), static_cast<std::size_t>(count), out.kind});
          }
        }
        if (n.extras.Has("params") && n.extras.Get("params").IsObject() &&
            n.extras.Get("params").Has("fps"))
          out.fps = number(n.extras.Get("params").Get("fps"), 0.0);
      }
    }
    // Parent cycles would make walks endless.
    for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
      int at = static_cast<int>(i);
      for (std::size_t steps = 0; at >= 0; ++steps) {
        if (steps > model_.nodes.size()) {
          error(fmt::format("node {} is its own ancestor", i));
          model_.nodes[i].parent = -1;
          break;
        }
        at = model_.nodes[static_cast<std::size_t>(at)].parent;
      }
    }
  }

  int kind_index(const std::string& kind) {
    if (kind.empty()) return 0;
    for (std::size_t i = 0; i < model_.kinds.size(); ++i)
      if (model_.kinds[i] == kind) return static_cast<int>(i);
    model_.kinds.push_back(kind);
    return static_cast<int>(model_.kinds.size()) - 1;
  }

  static Matrix4d local_matrix(const Node& n) {
    Eigen::Affine3d a = Eigen::Affine3d::Identity();
    a.translate(n.translation);
    a.rotate(n.rotation);
    a.scale(n.scale);
    return a.matrix();
  }

  bool walk(int index, int parent, const Matrix4d& parent_world, const std::string& kind,
            int depth) {
    if (depth > 256) {
      error("the node hierarchy is more than 256 levels deep");
      return false;
    }
    const auto i = static_cast<std::size_t>(index);
    if (!valid_index(index, gltf_.nodes)) {
      error(fmt::format("scene: node {} does not exist", index));
      return false;
    }
    if (visited_[i]) return true;  // a node listed twice is drawn once
    visited_[i] = true;
    Node& node = model_.nodes[i];
    if (parent >= 0 && node.parent != parent) node.parent = parent;
    if (node.kind.empty()) node.kind = kind;
    const Matrix4d world = parent_world * local_matrix(node);
    const tinygltf::Node& n = gltf_.nodes[i];
    if (n.mesh >= 0) {
      if (!valid_index(n.mesh, gltf_.meshes)) {
        error(fmt::format("node {}: mesh {} does not exist", index, n.mesh));
        return false;
      }
      const std::vector<int>& prims = mesh_primitives(n.mesh);
      for (int p : prims) {
        Instance inst;
        inst.primitive = p;
        inst.node = index;
        inst.world = world.cast<float>();
        inst.kind = kind_index(node.kind);
        // Exact bounds: every vertex, transformed.
        const Primitive& prim = model_.primitives[static_cast<std::size_t>(p)];
        for (std::size_t v = 0; v < prim.vertex_count(); ++v) {
          const Eigen::Map<const Eigen::Vector3f> position(
              &prim.vertices[v * Primitive::kFloatsPerVertex]);
          model_.bounds.extend((inst.world * position.homogeneous()).hnormalized());
        }
        model_.instances.push_back(inst);
      }
    }
    for (int child : n.children)
      if (!walk(child, index, world, node.kind, depth + 1)) return false;
    return true;
  }

  // Primitives of a mesh, converted once however many nodes use it.
  const std::vector<int>& mesh_primitives(int mesh) {
    auto it = mesh_cache_.find(mesh);
    if (it != mesh_cache_.end()) return it->second;
    std::vector<int>& list = mesh_cache_[mesh];
    const tinygltf::Mesh& m = gltf_.meshes[static_cast<std::size_t>(mesh)];
    for (std::size_t k = 0; k < m.primitives.size(); ++k) {
      Primitive p;
      if (convert_primitive(m, mesh, k, &p)) {
        list.push_back(static_cast<int>(model_.primitives.size()));
        model_.primitives.push_back(std::move(p));
      }
    }
    return list;
  }

  bool convert_primitive(const tinygltf::Mesh& mesh, int mesh_index, std::size_t k,
                         Primitive* out) {
    const tinygltf::Primitive& p = mesh.primitives[k];
    const std::string what = fmt::format("mesh '{}' primitive {}", mesh.name, k);
    if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        p.mode != TINYGLTF_MODE_TRIANGLE_FAN && p.mode != -1) {
      diagnostics_.warning({name_, 0, 0}, fmt::format("{}: points and lines are not drawn", what));
      return false;
    }
    const auto position = p.attributes.find("POSITION");
    if (position == p.attributes.end()) return false;  // nothing to draw (allowed by the spec)
    std::vector<float> pos, nrm, uv, col;
    if (!read_floats(position->second, 3, &pos, what.c_str())) return false;
    const std::size_t n = pos.size() / 3;
    if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end())
      if (!read_floats(it->second, 3, &nrm, what.c_str())) return false;
    out->material = p.material;
    if (p.material >= static_cast<int>(model_.materials.size())) {
      error(fmt::format("{}: material {} does not exist", what, p.material));
      return false;
    }
    const int set = p.material >= 0 ? texcoord_[static_cast<std::size_t>(p.material)] : 0;
    if (auto it = p.attributes.find(fmt::format("TEXCOORD_{}", set)); it != p.attributes.end())
      if (!read_floats(it->second, 2, &uv, what.c_str())) return false;
    if (auto it = p.attributes.find("COLOR_0"); it != p.attributes.end()) {
      const auto& a = gltf_.accessors[static_cast<std::size_t>(
          valid_index(it->second, gltf_.accessors) ? it->second : 0)];
      const int comps = valid_index(it->second, gltf_.accessors)
                            ? tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type))
                            : 4;
      if (!read_floats(it->second, comps, &col, what.c_str())) return false;
      if (comps == 3) {
        std::vector<float> rgba;
        for (std::size_t i = 0; i < n; ++i)
          rgba.insert(rgba.end(), {col[i * 3], col[i * 3 + 1], col[i * 3 + 2], 1.0f});
        col = std::move(rgba);
      }
    }
    std::vector<std::uint32_t> indices;
    if (p.indices >= 0) {
      if (!read_indices(p.indices, &indices)) return false;
    } else {
      indices.resize(n);
      for (std::size_t i = 0; i < n; ++i) indices[i] = static_cast<std::uint32_t>(i);
    }
    for (std::uint32_t i : indices)
      if (i >= n) {
        error(fmt::format("{}: index {} is past the {} vertices", what, i, n));
        return false;
      }
    // Strips and fans to a triangle list.
    if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP || p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      std::vector<std::uint32_t> list;
      for (std::size_t i = 2; i < indices.size(); ++i) {
        if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN)
          list.insert(list.end(), {indices[0], indices[i - 1], indices[i]});
        else if (i % 2 == 0)
          list.insert(list.end(), {indices[i - 2], indices[i - 1], indices[i]});
        else
          list.insert(list.end(), {indices[i - 1], indices[i - 2], indices[i]});
      }
      indices = std::move(list);
    }
    indices.resize(indices.size() / 3 * 3);
    if (col.size() != n * 4) col.clear();
    if (uv.size() != n * 2) uv.clear();
    const bool flat = nrm.size() != n * 3;  // no normals: flat shading, as the spec says
    // storey's merged layout: element nodes name index ranges of this primitive.
    std::vector<float> vertex_kind;
    if (auto it = merged_ranges_.find({mesh_index, static_cast<int>(k)});
        it != merged_ranges_.end() && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        p.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      vertex_kind.assign(n, 0.0f);
      for (const MergedRange& r : it->second) {
        const auto kind = static_cast<float>(kind_index(r.kind) + 1);
        for (std::size_t i = r.first; i < r.first + r.count && i < indices.size(); ++i)
          vertex_kind[indices[i]] = kind;
      }
    }
    auto emit = [&](std::size_t v, const Eigen::Vector3f& normal) {
      out->vertices.insert(
          out->vertices.end(),
          {pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], normal.x(), normal.y(), normal.z(),
           uv.empty() ? 0.0f : uv[v * 2], uv.empty() ? 0.0f : uv[v * 2 + 1],
           col.empty() ? 1.0f : col[v * 4], col.empty() ? 1.0f : col[v * 4 + 1],
           col.empty() ? 1.0f : col[v * 4 + 2], col.empty() ? 1.0f : col[v * 4 + 3],
           vertex_kind.empty() ? 0.0f : vertex_kind[v]});
      out->bounds.extend(Eigen::Vector3f(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]));
    };
    if (flat) {
      for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const Eigen::Map<const Eigen::Vector3f> a(&pos[indices[t] * 3]),
            b(&pos[indices[t + 1] * 3]), c(&pos[indices[t + 2] * 3]);
        const Eigen::Vector3f normal = (b - a).cross(c - a).normalized();
        for (int j = 0; j < 3; ++j) {
          emit(indices[t + static_cast<std::size_t>(j)], normal);
          out->indices.push_back(static_cast<std::uint32_t>(out->indices.size()));
        }
      }
    } else {
      for (std::size_t v = 0; v < n; ++v)
        emit(v, Eigen::Vector3f(nrm[v * 3], nrm[v * 3 + 1], nrm[v * 3 + 2]));
      out->indices = std::move(indices);
    }
    return !out->indices.empty();
  }

  void load_animations() {
    for (const tinygltf::Animation& a : gltf_.animations) {
      Animation out;
      out.name = a.name;
      for (const tinygltf::AnimationChannel& c : a.channels) {
        if (!valid_index(c.sampler, a.samplers) || !valid_index(c.target_node, gltf_.nodes))
          continue;
        AnimationChannel ch;
        ch.node = c.target_node;
        int comps = 3;
        if (c.target_path == "translation")
          ch.path = AnimatedPath::kTranslation;
        else if (c.target_path == "rotation") {
          ch.path = AnimatedPath::kRotation;
          comps = 4;
        } else if (c.target_path == "scale")
          ch.path = AnimatedPath::kScale;
        else
          continue;  // morph weights: not drawn
        const tinygltf::AnimationSampler& s = a.samplers[static_cast<std::size_t>(c.sampler)];
        ch.interpolation = s.interpolation == "STEP"          ? Interpolation::kStep
                           : s.interpolation == "CUBICSPLINE" ? Interpolation::kCubicSpline
                                                              : Interpolation::kLinear;
        const std::string what = fmt::format("animation '{}'", a.name);
        if (!read_floats(s.input, 1, &ch.times, what.c_str()) ||
            !read_floats(s.output, comps, &ch.values, what.c_str()))
          return;
        const std::size_t per_key = static_cast<std::size_t>(comps) *
                                    (ch.interpolation == Interpolation::kCubicSpline ? 3 : 1);
        if (ch.times.empty() || ch.values.size() != ch.times.size() * per_key) {
          error(fmt::format("{}: key times and values do not match", what));
          return;
        }
        for (std::size_t i = 1; i < ch.times.size(); ++i)
          if (!(ch.times[i] > ch.times[i - 1])) {
            error(fmt::format("{}: key times do not increase", what));
            return;
          }
        out.duration = std::max(out.duration, static_cast<double>(ch.times.back()));
        out.channels.push_back(std::move(ch));
      }
      model_.animations.push_back(std::move(out));
    }
  }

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

// Samples one channel at time t into a vector of 3 or 4 values.
Eigen::Vector4d sample(const AnimationChannel& ch, double t) {
  const std::size_t comps = ch.path == AnimatedPath::kRotation ? 4 : 3;
  const bool cubic = ch.interpolation == Interpolation::kCubicSpline;
  const std::size_t stride = comps * (cubic ? 3 : 1);
  auto value = [&](std::size_t key, std::size_t part) {
    Eigen::Vector4d v = Eigen::Vector4d::Zero();
    for (std::size_t c = 0; c < comps; ++c)
      v[static_cast<Eigen::Index>(c)] = ch.values[key * stride + part * comps + c];
    return v;
  };
  const std::size_t mid = cubic ? 1 : 0;
  const std::size_t n = ch.times.size();
  if (t <= ch.times.front() || n == 1) return value(0, mid);
  if (t >= ch.times.back()) return value(n - 1, mid);
  const auto upper = std::upper_bound(ch.times.begin(), ch.times.end(), t);
  const auto k = static_cast<std::size_t>(upper - ch.times.begin()) - 1;
  const double t0 = ch.times[k], t1 = ch.times[k + 1], dt = t1 - t0;
  const double u = (t - t0) / dt;
  Eigen::Vector4d result;
  if (ch.interpolation == Interpolation::kStep) return value(k, 0);
  if (cubic) {
    const double u2 = u * u, u3 = u2 * u;
    result = (2 * u3 - 3 * u2 + 1) * value(k, 1) + (u3 - 2 * u2 + u) * dt * value(k, 2) +
             (-2 * u3 + 3 * u2) * value(k + 1, 1) + (u3 - u2) * dt * value(k + 1, 0);
    if (comps == 4) result.normalize();
    return result;
  }
  if (comps == 4) {
    const Eigen::Vector4d a = value(k, 0), b = value(k + 1, 0);
    const Quaterniond qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
    const Quaterniond q = qa.slerp(u, qb);
    return {q.x(), q.y(), q.z(), q.w()};
  }
  return (1 - u) * value(k, 0) + u * value(k + 1, 0);
}

// tinygltf's image callback: PNG, JPEG and the other formats OpenCV reads, to RGBA8. `model` is
// the tinygltf::Model being loaded: tinygltf hands an image in a bufferView over without checking
// that the view lies inside its buffer, so that is checked here (its buffers and views are read
// before its images).
bool decode_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* model) {
  if (image->bufferView >= 0 && model) {
    const auto& gltf = *static_cast<const tinygltf::Model*>(model);
    const auto view_index = static_cast<std::size_t>(image->bufferView);
    const tinygltf::BufferView* view =
        view_index < gltf.bufferViews.size() ? &gltf.bufferViews[view_index] : nullptr;
    const tinygltf::Buffer* buffer =
        view && view->buffer >= 0 && static_cast<std::size_t>(view->buffer) < gltf.buffers.size()
            ? &gltf.buffers[static_cast<std::size_t>(view->buffer)]
            : nullptr;
    if (!buffer || view->byteLength > buffer->data.size() ||
        view->byteOffset > buffer->data.size() - view->byteLength) {
      if (err)
        *err += fmt::format("image {} ('{}'): its bufferView {} lies outside its buffer\n", index,
                            image->uri.empty() ? image->name : image->uri, image->bufferView);
      return false;
    }
  }
  cv::Mat decoded;
  if (size > 0)
    decoded = cv::imdecode(cv::Mat(1, size, CV_8UC1, const_cast<unsigned char*>(bytes)),
                           cv::IMREAD_UNCHANGED);
  if (decoded.empty()) {
    if (err)
      *err += fmt::format("image {} ('{}') cannot be decoded\n", index,
                          image->uri.empty() ? image->name : image->uri);
    return false;
  }
  if (decoded.depth() == CV_16U) decoded.convertTo(decoded, CV_8U, 1.0 / 257.0);
  cv::Mat rgba;
  switch (decoded.channels()) {
    case 1:
      cv::cvtColor(decoded, rgba, cv::COLOR_GRAY2RGBA);
      break;
    case 3:
      cv::cvtColor(decoded, rgba, cv::COLOR_BGR2RGBA);
      break;
    case 4:
      cv::cvtColor(decoded, rgba, cv::COLOR_BGRA2RGBA);
      break;
    default:
      if (err) *err += fmt::format("image {} has {} channels\n", index, decoded.channels());
      return false;
  }
  image->width = rgba.cols;
  image->height = rgba.rows;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(rgba.data, rgba.data + rgba.total() * 4);
  return true;
}

}  // namespace

std::size_t Model::triangle_count() const {
  std::size_t total = 0;
  for (const Instance& i : instances)
    total += primitives[static_cast<std::size_t>(i.primitive)].indices.size() / 3;
  return total;
}

Eigen::Matrix4d node_world(const Model& model, int node, const Animation* animation, double t) {
  Matrix4d world = Matrix4d::Identity();
  for (int at = node; at >= 0; at = model.nodes[static_cast<std::size_t>(at)].parent) {
    Node n = model.nodes[static_cast<std::size_t>(at)];
    if (animation != nullptr) {
      for (const AnimationChannel& ch : animation->channels) {
        if (ch.node != at) continue;
        const Eigen::Vector4d v = sample(ch, t);
        if (ch.path == AnimatedPath::kTranslation) n.translation = v.head<3>();
        if (ch.path == AnimatedPath::kScale) n.scale = v.head<3>();
        if (ch.path == AnimatedPath::kRotation)
          n.rotation = Quaterniond(v[3], v[0], v[1], v[2]).normalized();
      }
    }
    Eigen::Affine3d a = Eigen::Affine3d::Identity();
    a.translate(n.translation);
    a.rotate(n.rotation);
    a.scale(n.scale);
    world = a.matrix() * world;
  }
  return world;
}

namespace {

std::uint32_t read_le32(std::string_view bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
    v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(i)]);
  return v;
}

// The GLB container's header and chunk lengths, checked before tinygltf reads them: its own
// check of the BIN chunk forgets the chunk's 8-byte header and lets a buffer be copied from past
// the end of the input.
std::optional<std::string> glb_container_error(std::string_view bytes) {
  if (bytes.size() < 20) return "shorter than a GLB header and a JSON chunk header";
  if (read_le32(bytes, 4) != 2) return fmt::format("GLB version {}, not 2", read_le32(bytes, 4));
  const std::uint64_t length = read_le32(bytes, 8);
  if (length > bytes.size())
    return fmt::format("the header says {} bytes, the file has {}", length, bytes.size());
  const std::uint64_t json_end = 20ull + read_le32(bytes, 12);
  if (read_le32(bytes, 16) != 0x4E4F534Au) return "the first chunk is not JSON";
  if (json_end > length) return "the JSON chunk runs past the end of the file";
  if (json_end == length) return std::nullopt;
  if (json_end + 8 > length) return "a chunk header is cut short";
  const std::uint64_t bin_end = json_end + 8 + read_le32(bytes, static_cast<std::size_t>(json_end));
  if (bin_end > length) return "the BIN chunk runs past the end of the file";
  return std::nullopt;
}

}  // namespace

std::optional<Model> load_model_from_memory(std::string_view bytes,
                                            const std::filesystem::path& base_directory,
                                            const std::string& name,
                                            const LoadModelOptions& options,
                                            DiagnosticList& diagnostics) {
  tinygltf::Model gltf;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(decode_image, &gltf);
  if (!options.external_files) {
    tinygltf::FsCallbacks closed{};
    closed.FileExists = [](const std::string&, void*) { return false; };
    closed.ExpandFilePath = [](const std::string& p, void*) { return p; };
    closed.ReadWholeFile = [](std::vector<unsigned char>*, std::string* err, const std::string& p,
                              void*) {
      if (err) *err += "external file '" + p + "' is not allowed\n";
      return false;
    };
    closed.WriteWholeFile = [](std::string*, const std::string&, const std::vector<unsigned char>&,
                               void*) { return false; };
    loader.SetFsCallbacks(closed);
  }
  std::string err, warn;
  if (bytes.size() > 0xffffffffu) {
    diagnostics.error({name, 0, 0}, "file is larger than 4 GiB");
    return std::nullopt;
  }
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  if (binary) {
    if (const std::optional<std::string> why = glb_container_error(bytes)) {
      diagnostics.error({name, 0, 0}, "not a readable glTF 2.0 GLB: " + *why);
      return std::nullopt;
    }
  }
  const std::string base = base_directory.string();
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&gltf, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), base)
             : loader.LoadASCIIFromString(&gltf, &err, &warn, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), base);
  if (!ok) {
    std::string message = err.empty() ? warn : err;
    while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
      message.pop_back();
    for (char& c : message)
      if (c == '\n') c = ';';
    diagnostics.error({name, 0, 0},
                      fmt::format("not a readable glTF 2.0 {}: {}", binary ? "GLB" : "file",
                                  message.empty() ? "parse failed" : message));
    return std::nullopt;
  }
  Model model;
  Loader l(gltf, name, diagnostics);
  if (!l.load(options, &model)) return std::nullopt;
  return model;
}

std::optional<Model> load_model(const std::filesystem::path& path, const LoadModelOptions& options,
                                DiagnosticList& diagnostics) {
  std::string why;
  const std::optional<std::string> bytes = read_file(path, &why);
  if (!bytes) {
    diagnostics.error({path.string(), 0, 0}, why);
    return std::nullopt;
  }
  return load_model_from_memory(*bytes, path.parent_path(), path.string(), options, diagnostics);
}

}  // namespace storey::renderer
