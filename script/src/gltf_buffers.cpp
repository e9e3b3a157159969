// The binary side of the glTF encoding: primitives' vertex data and indices gathered into blocks
// (one buffer view each) with their accessors, materials and their images, the merged layout's
// per-level meshes, camera animation data, and the buffer's layout.
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "gltf_encoder.hpp"

namespace storey::script::detail {
namespace {

using Eigen::Vector3d;

constexpr int kFloat = 5126, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

}  // namespace

int GltfEncoder::accessor(BlockId block, std::size_t offset, int component, std::size_t count,
                          const char* type, const std::vector<double>& min,
                          const std::vector<double>& max) {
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

int GltfEncoder::material_index(const std::string& id) {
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
  m["extras"] = {{"kind", "material"}, {"id", id}, {"texture_size", {def.size.x(), def.size.y()}}};
  if (!def.pattern.empty()) {
    m["extras"]["pattern"] = def.pattern;
    m["extras"]["seed"] = def.seed;
  }
  materials_.push_back(std::move(m));
  const int index = static_cast<int>(materials_.size()) - 1;
  material_indices_[id] = index;
  return index;
}

int GltfEncoder::image_view(const std::string& bytes) {
  pending_images_.push_back(&bytes);
  return -1 - static_cast<int>(pending_images_.size() - 1);  // fixed up in finish_buffer_views
}

GltfEncoder::Json GltfEncoder::primitive_json(const Primitive& p) {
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

int GltfEncoder::mesh_for(const ElementGeometry& g) {
  auto found = mesh_indices_.find(g.mesh.get());
  if (found != mesh_indices_.end()) return found->second;
  Json prims = Json::array();
  for (const Primitive& p : g.primitives()) prims.push_back(primitive_json(p));
  meshes_.push_back({{"name", g.element->id()}, {"primitives", std::move(prims)}});
  const int index = static_cast<int>(meshes_.size()) - 1;
  mesh_indices_[g.mesh.get()] = index;
  return index;
}

void GltfEncoder::add_merged() {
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
  std::unordered_map<std::string, std::map<std::string, std::pair<std::size_t, std::size_t>>> sizes;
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
    Eigen::Affine3d t = Eigen::Translation3d(g.translation) * g.rotation * Eigen::Scaling(g.scale);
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
        const Vector3d n =
            (normal_matrix * Vector3d(p.normals[3 * i], p.normals[3 * i + 1], p.normals[3 * i + 2]))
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
      const auto primitive = std::find(order.begin(), order.end(), range.material) - order.begin();
      r.push_back({{"mesh", mesh_of_level[g.level]},
                   {"primitive", primitive},
                   {"first_index", range.first},
                   {"index_count", range.count}});
    }
    node.extras = {{"merged_ranges", std::move(r)}};
    add_node(std::move(node), level_nodes_.at(g.level));
  }
}

void GltfEncoder::add_animation(const std::string& name, int node,
                                const std::vector<CameraKey>& keys) {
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

void GltfEncoder::finish_buffer_views() {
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

}  // namespace storey::script::detail
