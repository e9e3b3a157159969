// glTF 2.0 encoding of a built scene (JSON through nlohmann::json, binary buffer by hand) and the
// .glb container; the cameras' keyframes come from camera_keys.cpp.
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "build.hpp"
#include "params.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/compile.hpp"

namespace storey::script {
namespace {

using detail::BuiltScene;
using detail::ElementGeometry;
using detail::Primitive;
using Json = nlohmann::ordered_json;
using Eigen::Vector3d;

constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

void append_le(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

// Numbers in extras read as the script wrote them: metres and degrees, rounded to a micrometre.
double tidy(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;
}

// Elements stand on a level (given or the default one); views and paths only when they name one.
bool has_level_param(const Element& e) {
  if (e.kind() == "view" || e.kind() == "path") return e.find_given("level") != nullptr;
  return e.kind() != "level" && e.kind() != "material";
}

void write_string(std::string& out, std::string_view text) {
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  out += '"';
}

void write_number(std::string& out, double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    fmt::format_to(std::back_inserter(out), "{}", static_cast<long long>(v));
  } else {
    fmt::format_to(std::back_inserter(out), "{}", v);
  }
}

void write_value(std::string& out, const Value& v) {
  switch (v.type) {
    case Value::Type::kNumber:
      write_number(
          out, tidy(v.dimension == Dimension::kAngle ? v.number * kDegreesPerRadian : v.number));
      return;
    case Value::Type::kString:
    case Value::Type::kName:
      write_string(out, v.text);
      return;
    case Value::Type::kBool:
      out += v.boolean ? "true" : "false";
      return;
    case Value::Type::kTuple:
    case Value::Type::kList:
      out += '[';
      for (std::size_t i = 0; i < v.items.size(); ++i) {
        if (i > 0) out += ',';
        write_value(out, v.items[i]);
      }
      out += ']';
      return;
  }
}

// An element's extras {kind, id, level, params}, written as text (building them as
// nlohmann::json trees first costs more than the rest of compiling); `more` adds keys.
void write_element_extras(std::string& out, const Scene& scene, const Element& e,
                          const Json& more) {
  out += "{\"kind\":";
  write_string(out, e.kind());
  out += ",\"id\":";
  write_string(out, e.id());
  const std::string level = level_of(scene, e);
  const bool on_level = e.kind() != "level" && e.kind() != "view" && e.kind() != "path";
  if (on_level) {
    out += ",\"level\":";
    write_string(out, level);
  }
  out += ",\"params\":{";
  bool first = true;
  for (const ParamSpec& spec : e.spec().params) {
    const Value* v = e.value(spec.name);
    if (v == nullptr || spec.name == "level") continue;
    if (!first) out += ',';
    first = false;
    write_string(out, spec.name);
    out += ':';
    write_value(out, *v);
  }
  if (has_level_param(e)) {
    if (!first) out += ',';
    out += "\"level\":";
    write_string(out, level);
  }
  out += '}';
  if (more.is_object()) {
    for (const auto& [key, value] : more.items()) {
      out += ',';
      write_string(out, key);
      out += ':';
      out += value.dump();
    }
  }
  out += '}';
}

class Encoder {
 public:
  Encoder(const Scene& scene, const BuiltScene& built, const CompileOptions& options)
      : scene_(scene), built_(built), options_(options) {}

  GltfAsset run() {
    NodeRecord root;
    root.name = "storey";
    root.rotation = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};  // z up (storey) to y up (glTF)
    add_node(std::move(root), -1);
    add_levels();
    if (options_.layout == GltfLayout::kElements) {
      add_element_nodes();
    } else {
      add_merged();
    }
    add_cameras();
    finish_buffer_views();
    // The document's members in a fixed order; all but the nodes through nlohmann::json.
    Json doc = Json::object();
    doc["asset"] = {{"version", "2.0"}, {"generator", options_.generator}};
    doc["scene"] = 0;
    doc["scenes"] = Json::array({{{"name", "storey"}, {"nodes", {0}}}});
    doc["nodes"] = "@nodes";
    if (!meshes_.empty()) doc["meshes"] = std::move(meshes_);
    if (!materials_.empty()) doc["materials"] = std::move(materials_);
    if (!textures_.empty()) {
      doc["textures"] = std::move(textures_);
      doc["images"] = std::move(images_);
      doc["samplers"] = Json::array(
          {{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 10497}, {"wrapT", 10497}}});
    }
    if (!cameras_.empty()) doc["cameras"] = std::move(cameras_);
    if (!animations_.empty()) doc["animations"] = std::move(animations_);
    if (!accessors_.empty()) doc["accessors"] = std::move(accessors_);
    if (!buffer_views_.empty()) doc["bufferViews"] = std::move(buffer_views_);
    if (!bin_.empty()) doc["buffers"] = Json::array({{{"byteLength", bin_.size()}}});
    GltfAsset asset;
    for (const auto& [key, value] : doc.items()) {
      asset.json += asset.json.empty() ? "{" : ",";
      write_string(asset.json, key);
      asset.json += ':';
      asset.json += key == "nodes" ? nodes_json() : value.dump();
    }
    asset.json += '}';
    asset.bin = std::move(bin_);
    return asset;
  }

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

  int add_node(NodeRecord node, int parent) {
    nodes_.push_back(std::move(node));
    const int index = static_cast<int>(nodes_.size()) - 1;
    if (parent >= 0) nodes_[parent].children.push_back(index);
    return index;
  }

  std::string nodes_json() const {
    std::string out = "[";
    out.reserve(nodes_.size() * 300);
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const NodeRecord& n = nodes_[i];
      if (i > 0) out += ',';
      out += "{\"name\":";
      write_string(out, n.name);
      auto array = [&](const char* key, const double* v, int count) {
        out += ",\"";
        out += key;
        out += "\":[";
        for (int k = 0; k < count; ++k) {
          if (k > 0) out += ',';
          fmt::format_to(std::back_inserter(out), "{}", v[k]);
        }
        out += ']';
      };
      if (n.translation) array("translation", n.translation->data(), 3);
      if (n.rotation) array("rotation", n.rotation->data(), 4);
      if (n.scale) array("scale", n.scale->data(), 3);
      if (n.mesh >= 0) fmt::format_to(std::back_inserter(out), ",\"mesh\":{}", n.mesh);
      if (n.camera >= 0) fmt::format_to(std::back_inserter(out), ",\"camera\":{}", n.camera);
      if (!n.children.empty()) {
        out += ",\"children\":[";
        for (std::size_t k = 0; k < n.children.size(); ++k) {
          if (k > 0) out += ',';
          fmt::format_to(std::back_inserter(out), "{}", n.children[k]);
        }
        out += ']';
      }
      if (n.element != nullptr) {
        out += ",\"extras\":";
        write_element_extras(out, scene_, *n.element, n.extras);
      } else if (!n.extras.is_null()) {
        out += ",\"extras\":";
        out += n.extras.dump();
      }
      out += '}';
    }
    out += ']';
    return out;
  }

  // Data is gathered per kind into four blocks (positions, normals, uvs, indices) and one for
  // animation data, each a buffer view; images get one buffer view each.
  struct Block {
    std::string bytes;
    int target = 0;
    int stride = 0;
    int view = -1;
  };
  enum BlockId { kPositions, kNormals, kUvs, kIndices, kAnimation, kBlockCount };

  static void append(std::string& out, const void* data, std::size_t size) {
    out.append(static_cast<const char*>(data), size);
  }

  int accessor(BlockId block, std::size_t offset, int component, std::size_t count,
               const char* type, const std::vector<double>& min = {},
               const std::vector<double>& max = {}) {
    Json a = {{"bufferView", static_cast<int>(block)},
              {"byteOffset", offset},
              {"componentType", component},
              {"count", count},
              {"type", type}};
    if (!min.empty()) {
      a["min"] = min;
      a["max"] = max;
    }
    accessors_.push_back(std::move(a));
    return static_cast<int>(accessors_.size()) - 1;
  }

  int material_index(const std::string& id) {
    auto found = material_indices_.find(id);
    if (found != material_indices_.end()) return found->second;
    const detail::MaterialDefinition& def = built_.materials.at(id);
    Json pbr = {{"baseColorFactor", {def.color.x(), def.color.y(), def.color.z(), def.color.w()}},
                {"metallicFactor", def.metallic},
                {"roughnessFactor", def.roughness}};
    if (!def.image.empty()) {
      const int image = static_cast<int>(images_.size());
      images_.push_back(
          {{"name", id}, {"bufferView", image_view(def.image)}, {"mimeType", def.image_mime}});
      textures_.push_back({{"sampler", 0}, {"source", image}});
      pbr["baseColorTexture"] = {{"index", static_cast<int>(textures_.size()) - 1}};
    }
    Json m = {{"name", id}, {"pbrMetallicRoughness", std::move(pbr)}};
    if (def.blend) m["alphaMode"] = "BLEND";
    if (def.double_sided) m["doubleSided"] = true;
    m["extras"] = {
        {"kind", "material"}, {"id", id}, {"texture_size", {def.size.x(), def.size.y()}}};
    if (!def.pattern.empty()) {
      m["extras"]["pattern"] = def.pattern;
      m["extras"]["seed"] = def.seed;
    }
    materials_.push_back(std::move(m));
    const int index = static_cast<int>(materials_.size()) - 1;
    material_indices_[id] = index;
    return index;
  }

  int image_view(const std::string& bytes) {
    pending_images_.push_back(&bytes);
    return -1 - static_cast<int>(pending_images_.size() - 1);  // fixed up in finish_buffer_views
  }

  // Writes one primitive's vertex data (UVs divided by its material's texture size), returns
  // the glTF primitive object.
  Json primitive_json(const Primitive& p) {
    const detail::MaterialDefinition& def = built_.materials.at(p.material);
    const std::size_t n = p.vertex_count();
    const std::vector<float>& positions = p.positions;
    const std::vector<float>& normals = p.normals;
    std::vector<double> lo(3, 1e300), hi(3, -1e300);
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min<double>(lo[k], positions[3 * i + k]);
        hi[k] = std::max<double>(hi[k], positions[3 * i + k]);
      }
    }
    std::vector<float> uvs(p.uvs.size());
    for (std::size_t i = 0; i < n; ++i) {
      uvs[2 * i] = static_cast<float>(p.uvs[2 * i] / def.size.x());
      uvs[2 * i + 1] = static_cast<float>(p.uvs[2 * i + 1] / def.size.y());
    }
    Json attributes = Json::object();
    attributes["POSITION"] =
        accessor(kPositions, blocks_[kPositions].bytes.size(), kFloat, n, "VEC3", lo, hi);
    append(blocks_[kPositions].bytes, positions.data(), positions.size() * sizeof(float));
    attributes["NORMAL"] = accessor(kNormals, blocks_[kNormals].bytes.size(), kFloat, n, "VEC3");
    append(blocks_[kNormals].bytes, normals.data(), normals.size() * sizeof(float));
    attributes["TEXCOORD_0"] = accessor(kUvs, blocks_[kUvs].bytes.size(), kFloat, n, "VEC2");
    append(blocks_[kUvs].bytes, uvs.data(), uvs.size() * sizeof(float));
    std::string& ib = blocks_[kIndices].bytes;
    int indices = 0;
    if (n <= 65535) {
      indices = accessor(kIndices, ib.size(), kUnsignedShort, p.indices.size(), "SCALAR");
      for (std::uint32_t i : p.indices) {
        const auto s = static_cast<std::uint16_t>(i);
        append(ib, &s, 2);
      }
      while (ib.size() % 4 != 0) ib.push_back('\0');
    } else {
      indices = accessor(kIndices, ib.size(), kUnsignedInt, p.indices.size(), "SCALAR");
      append(ib, p.indices.data(), p.indices.size() * 4);
    }
    return {{"attributes", std::move(attributes)},
            {"indices", indices},
            {"material", material_index(p.material)}};
  }

  // Elements sharing a mesh (see ElementGeometry::mesh) share its glTF mesh.
  int mesh_for(const ElementGeometry& g) {
    auto found = mesh_indices_.find(g.mesh.get());
    if (found != mesh_indices_.end()) return found->second;
    Json prims = Json::array();
    for (const Primitive& p : g.primitives()) prims.push_back(primitive_json(p));
    meshes_.push_back({{"name", g.element->id()}, {"primitives", std::move(prims)}});
    const int index = static_cast<int>(meshes_.size()) - 1;
    mesh_indices_[g.mesh.get()] = index;
    return index;
  }

  void add_levels() {
    auto add_level = [&](const std::string& id, const Element* e) {
      NodeRecord node;
      node.name = id;
      const double z = e != nullptr ? detail::number(*e, "z") : 0.0;
      if (z != 0.0) node.translation = {0.0, 0.0, z};
      node.element = e;
      if (e == nullptr) node.extras = Json{{"kind", "level"}, {"id", id}, {"params", {{"z", 0.0}}}};
      level_nodes_[id] = add_node(std::move(node), 0);
    };
    if (scene_.uses_implicit_level()) add_level(std::string(kImplicitLevelId), nullptr);
    for (const Element& e : scene_.elements()) {
      if (e.kind() == "level") add_level(e.id(), &e);
    }
  }

  static NodeRecord element_node(const ElementGeometry& g) {
    NodeRecord node;
    node.name = g.element->id();
    node.element = g.element;
    if (!g.translation.isZero(0.0))
      node.translation = {g.translation.x(), g.translation.y(), g.translation.z()};
    const Eigen::Quaterniond q = g.rotation.normalized();
    if (std::fabs(q.w()) < 1.0 - 1e-15) node.rotation = {q.x(), q.y(), q.z(), q.w()};
    if (!g.scale.isOnes(0.0)) node.scale = {g.scale.x(), g.scale.y(), g.scale.z()};
    return node;
  }

  void add_element_nodes() {
    for (const ElementGeometry& g : built_.geometries) {
      NodeRecord node = element_node(g);
      if (g.mesh) node.mesh = mesh_for(g);
      add_node(std::move(node), level_nodes_.at(g.level));
    }
  }

  void add_merged() {
    // Per level: one primitive per material, all elements transformed into the level frame.
    std::vector<std::string> levels;
    std::unordered_map<std::string, std::map<std::string, Primitive>> merged;
    std::unordered_map<std::string, std::vector<std::string>> material_order;
    struct Range {
      std::string material;
      std::size_t first, count;
    };
    std::vector<std::vector<Range>> ranges(built_.geometries.size());
    // Sizes first, so that the merged arrays are allocated once instead of grown.
    std::unordered_map<std::string, std::map<std::string, std::pair<std::size_t, std::size_t>>>
        sizes;
    for (const ElementGeometry& g : built_.geometries) {
      for (const Primitive& p : g.primitives()) {
        auto& [vertices, indices] = sizes[g.level][p.material];
        vertices += p.vertex_count();
        indices += p.indices.size();
      }
    }
    for (const auto& [level, by_material] : sizes) {
      for (const auto& [material, size] : by_material) {
        Primitive& target = merged[level][material];
        target.positions.reserve(3 * size.first);
        target.normals.reserve(3 * size.first);
        target.uvs.reserve(2 * size.first);
        target.indices.reserve(size.second);
      }
    }
    std::unordered_set<std::string> seen_levels;
    for (std::size_t gi = 0; gi < built_.geometries.size(); ++gi) {
      const ElementGeometry& g = built_.geometries[gi];
      if (seen_levels.insert(g.level).second) levels.push_back(g.level);
      auto& by_material = merged[g.level];
      Eigen::Affine3d t =
          Eigen::Translation3d(g.translation) * g.rotation * Eigen::Scaling(g.scale);
      const Eigen::Matrix3d normal_matrix = t.linear().inverse().transpose();
      for (const Primitive& p : g.primitives()) {
        Primitive& target = by_material[p.material];
        if (target.material.empty()) {
          material_order[g.level].push_back(p.material);
          target.material = p.material;
        }
        const auto base = static_cast<std::uint32_t>(target.vertex_count());
        ranges[gi].push_back({p.material, target.indices.size(), p.indices.size()});
        for (std::size_t i = 0; i < p.vertex_count(); ++i) {
          const Vector3d v =
              t * Vector3d(p.positions[3 * i], p.positions[3 * i + 1], p.positions[3 * i + 2]);
          const Vector3d n = (normal_matrix * Vector3d(p.normals[3 * i], p.normals[3 * i + 1],
                                                       p.normals[3 * i + 2]))
                                 .normalized();
          // UVs stay in the element's own frame, so textures keep their placement.
          target.add_vertex(v, n, {p.uvs[2 * i], p.uvs[2 * i + 1]});
        }
        for (std::uint32_t i : p.indices) target.indices.push_back(base + i);
      }
    }
    std::size_t vertices = 0, indices = 0;
    for (const auto& [level, by_material] : sizes) {
      for (const auto& [material, size] : by_material) {
        vertices += size.first;
        indices += size.second;
      }
    }
    blocks_[kPositions].bytes.reserve(12 * vertices);
    blocks_[kNormals].bytes.reserve(12 * vertices);
    blocks_[kUvs].bytes.reserve(8 * vertices);
    blocks_[kIndices].bytes.reserve(4 * indices + 4 * sizes.size() * 16);
    std::unordered_map<std::string, int> mesh_of_level;
    for (const std::string& level : levels) {
      Json prims = Json::array();
      for (const std::string& m : material_order[level])
        prims.push_back(primitive_json(merged[level][m]));
      meshes_.push_back({{"name", level + ".merged"}, {"primitives", std::move(prims)}});
      mesh_of_level[level] = static_cast<int>(meshes_.size()) - 1;
      NodeRecord node;
      node.name = level + ".merged";
      node.mesh = mesh_of_level[level];
      node.extras = {{"kind", "merged"}, {"level", level}};
      add_node(std::move(node), level_nodes_.at(level));
    }
    for (std::size_t gi = 0; gi < built_.geometries.size(); ++gi) {
      const ElementGeometry& g = built_.geometries[gi];
      NodeRecord node = element_node(g);
      Json r = Json::array();
      for (const Range& range : ranges[gi]) {
        const auto& order = material_order[g.level];
        const auto primitive =
            std::find(order.begin(), order.end(), range.material) - order.begin();
        r.push_back({{"mesh", mesh_of_level[g.level]},
                     {"primitive", primitive},
                     {"first_index", range.first},
                     {"index_count", range.count}});
      }
      node.extras = {{"merged_ranges", std::move(r)}};
      add_node(std::move(node), level_nodes_.at(g.level));
    }
  }

  void add_cameras() {
    for (const Element& e : scene_.elements()) {
      if (e.kind() != "view" && e.kind() != "path") continue;
      const std::vector<CameraKey> keys = camera_keys(scene_, e);
      cameras_.push_back(
          {{"name", e.id()},
           {"type", "perspective"},
           {"perspective",
            {{"yfov", detail::number(e, "fov")}, {"znear", 0.05}, {"zfar", 1000.0}}}});
      NodeRecord node;
      node.name = e.id();
      node.camera = static_cast<int>(cameras_.size()) - 1;
      const CameraKey& first = keys.front();
      node.translation = {first.position.x(), first.position.y(), first.position.z()};
      const Eigen::Quaterniond& q = first.orientation;
      node.rotation = {q.x(), q.y(), q.z(), q.w()};
      node.element = &e;
      Json extras = Json::object();
      if (e.kind() == "path") {
        extras["duration"] = tidy(keys.back().time);
        extras["frames"] =
            static_cast<long long>(std::floor(keys.back().time * detail::number(e, "fps"))) + 1;
      }
      if (scene_.start() == e.id()) extras["start"] = true;
      node.extras = std::move(extras);
      const int index = add_node(std::move(node), 0);
      if (e.kind() == "path") add_animation(e.id(), index, keys);
    }
  }

  void add_animation(const std::string& name, int node, const std::vector<CameraKey>& keys) {
    std::string& b = blocks_[kAnimation].bytes;
    const std::size_t n = keys.size();
    std::vector<float> times, translations, rotations;
    for (const CameraKey& k : keys) {
      times.push_back(static_cast<float>(k.time));
      translations.insert(translations.end(),
                          {static_cast<float>(k.position.x()), static_cast<float>(k.position.y()),
                           static_cast<float>(k.position.z())});
      rotations.insert(
          rotations.end(),
          {static_cast<float>(k.orientation.x()), static_cast<float>(k.orientation.y()),
           static_cast<float>(k.orientation.z()), static_cast<float>(k.orientation.w())});
    }
    const int input =
        accessor(kAnimation, b.size(), kFloat, n, "SCALAR", {times.front()}, {times.back()});
    append(b, times.data(), times.size() * 4);
    const int t_out = accessor(kAnimation, b.size(), kFloat, n, "VEC3");
    append(b, translations.data(), translations.size() * 4);
    const int r_out = accessor(kAnimation, b.size(), kFloat, n, "VEC4");
    append(b, rotations.data(), rotations.size() * 4);
    animations_.push_back(
        {{"name", name},
         {"samplers",
          Json::array({{{"input", input}, {"output", t_out}, {"interpolation", "LINEAR"}},
                       {{"input", input}, {"output", r_out}, {"interpolation", "LINEAR"}}})},
         {"channels",
          Json::array({{{"sampler", 0}, {"target", {{"node", node}, {"path", "translation"}}}},
                       {{"sampler", 1}, {"target", {{"node", node}, {"path", "rotation"}}}}})}});
  }

  // Lays the blocks and images out in the buffer and turns block ids into buffer view indices.
  void finish_buffer_views() {
    blocks_[kPositions].target = kArrayBuffer;
    blocks_[kPositions].stride = 12;
    blocks_[kNormals].target = kArrayBuffer;
    blocks_[kNormals].stride = 12;
    blocks_[kUvs].target = kArrayBuffer;
    blocks_[kUvs].stride = 8;
    blocks_[kIndices].target = kElementArrayBuffer;
    auto add_view = [&](const std::string& bytes, int target, int stride) {
      while (bin_.size() % 4 != 0) bin_.push_back('\0');
      Json v = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes.size()}};
      if (stride > 0) v["byteStride"] = stride;
      if (target > 0) v["target"] = target;
      bin_ += bytes;
      buffer_views_.push_back(std::move(v));
      return static_cast<int>(buffer_views_.size()) - 1;
    };
    std::size_t total = 0;
    for (const Block& b : blocks_) total += b.bytes.size() + 4;
    for (const std::string* image : pending_images_) total += image->size() + 4;
    bin_.reserve(total);
    for (int b = 0; b < kBlockCount; ++b) {
      if (!blocks_[b].bytes.empty())
        blocks_[b].view = add_view(blocks_[b].bytes, blocks_[b].target, blocks_[b].stride);
      std::string().swap(blocks_[b].bytes);  // copied into the buffer; free it now
    }
    for (Json& a : accessors_) a["bufferView"] = blocks_[a["bufferView"].get<int>()].view;
    std::vector<int> image_views;
    for (const std::string* image : pending_images_) image_views.push_back(add_view(*image, 0, 0));
    for (Json& image : images_)
      image["bufferView"] = image_views[-1 - image["bufferView"].get<int>()];
    while (bin_.size() % 4 != 0) bin_.push_back('\0');
  }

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

}  // namespace

std::optional<GltfAsset> compile_scene(const Scene& scene, const CompileOptions& options,
                                       DiagnosticList& diagnostics) {
  BuiltScene built;
  if (!detail::build_scene(scene, &built, diagnostics, options.progress)) return std::nullopt;
  return Encoder(scene, built, options).run();
}

std::uint64_t glb_size(const GltfAsset& asset) {
  const std::uint64_t json = (asset.json.size() + 3) / 4 * 4;
  const std::uint64_t bin = (asset.bin.size() + 3) / 4 * 4;
  return 12 + 8 + json + (bin == 0 ? 0 : 8 + bin);
}

std::string encode_glb(const GltfAsset& asset) {
  // Chunks are padded to 4 bytes: the JSON with spaces, the binary buffer with zeros.
  const std::size_t json_size = (asset.json.size() + 3) / 4 * 4;
  const std::size_t bin_size = (asset.bin.size() + 3) / 4 * 4;
  std::string out;
  out.reserve(glb_size(asset));
  auto u32 = [&](std::uint64_t v) { append_le(out, static_cast<std::uint32_t>(v)); };
  out += "glTF";
  u32(2);
  u32(glb_size(asset));
  u32(json_size);
  out += "JSON";
  out += asset.json;
  out.append(json_size - asset.json.size(), ' ');
  if (bin_size > 0) {
    u32(bin_size);
    out.append("BIN\0", 4);
    out += asset.bin;
    out.append(bin_size - asset.bin.size(), '\0');
  }
  return out;
}

bool write_gltf(const GltfAsset& asset, const std::filesystem::path& path, std::string* error) {
  const std::string ext = path.extension().string();
  if (ext == ".glb") {
    if (glb_size(asset) > 0xFFFFFFFFULL) {
      *error = "the scene is larger than the 4 GiB a .glb can hold; write a .gltf instead";
      return false;
    }
    return write_file_atomically(path, encode_glb(asset), error);
  }
  if (ext != ".gltf") {
    *error = "the output must end in .glb or .gltf";
    return false;
  }
  // .gltf: the JSON names its .bin beside it; the .bin is written first so that a complete
  // .gltf never points at a missing buffer.
  std::filesystem::path bin_path = path;
  bin_path.replace_extension(".bin");
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(asset.json);
  if (!asset.bin.empty()) {
    doc["buffers"][0]["uri"] = bin_path.filename().string();
    if (!write_file_atomically(bin_path, asset.bin, error)) return false;
  }
  if (!write_file_atomically(path, doc.dump(2), error)) {
    std::error_code ec;
    std::filesystem::remove(bin_path, ec);
    return false;
  }
  return true;
}

}  // namespace storey::script
