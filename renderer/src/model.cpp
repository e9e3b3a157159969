// Loading a glTF into a Model: the file and its container checked, the required extensions,
// cameras, the node hierarchy flattened into instances, and each mesh's primitives converted.
#include "storey/renderer/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <set>

#include "model_internal.hpp"
#include "storey/core/file_io.hpp"

namespace storey::renderer {
namespace {

using Eigen::Matrix4d;
using Eigen::Quaterniond;

// Extensions the renderer draws; any other in extensionsRequired is an error.
const std::set<std::string>& supported_extensions() {
  static const std::set<std::string> names = {"KHR_materials_unlit", "KHR_texture_transform",
                                              "KHR_mesh_quantization",
                                              "KHR_materials_emissive_strength"};
  return names;
}

}  // namespace

namespace detail {

bool Loader::load(const LoadModelOptions& options, std::uint64_t input_bytes, Model* out) {
  model_.source = name_;
  input_bytes_ = input_bytes;
  max_decoded_bytes_ = options.max_decoded_bytes != 0
                           ? options.max_decoded_bytes
                           : (std::uint64_t{64} << 20) + 64 * input_bytes;
  max_drawn_vertices_ = options.max_drawn_vertices;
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
  count_accessor_uses();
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

void Loader::load_cameras() {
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

void Loader::load_nodes() {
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
          // Casts only of values they hold (NaN fails every comparison).
          constexpr double kMaxIndex = 2147483647.0, kMaxCount = 9007199254740992.0;
          if (!(mesh >= 0 && mesh <= kMaxIndex && prim >= 0 && prim <= kMaxIndex && first >= 0 &&
                first <= kMaxCount && count >= 0 && count <= kMaxCount))
            continue;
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

int Loader::kind_index(const std::string& kind) {
  if (kind.empty()) return 0;
  for (std::size_t i = 0; i < model_.kinds.size(); ++i)
    if (model_.kinds[i] == kind) return static_cast<int>(i);
  model_.kinds.push_back(kind);
  return static_cast<int>(model_.kinds.size()) - 1;
}

Matrix4d Loader::local_matrix(const Node& n) {
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  a.translate(n.translation);
  a.rotate(n.rotation);
  a.scale(n.scale);
  return a.matrix();
}

bool Loader::walk(int index, int parent, const Matrix4d& parent_world, const std::string& kind,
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
    if (over_budget_) return false;
    for (int p : prims) {
      Instance inst;
      inst.primitive = p;
      inst.node = index;
      inst.world = world.cast<float>();
      inst.kind = kind_index(node.kind);
      // Exact bounds: every vertex, transformed.
      const Primitive& prim = model_.primitives[static_cast<std::size_t>(p)];
      drawn_vertices_ += prim.vertex_count();
      if (drawn_vertices_ > max_drawn_vertices_) {
        error(fmt::format(
            "node {}: its instances pass the limit of {} vertices drawn in all (a mesh's vertices "
            "count once per node that draws it; the loader's max_drawn_vertices)",
            index, max_drawn_vertices_));
        return false;
      }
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

std::optional<Loader::PrimitiveKey> Loader::primitive_key(const tinygltf::Mesh& mesh,
                                                          int mesh_index, std::size_t k) const {
  // storey's merged layout gives this primitive vertex kinds of its own: not shared.
  if (mesh_index >= 0 && merged_ranges_.count({mesh_index, static_cast<int>(k)}))
    return std::nullopt;
  const tinygltf::Primitive& p = mesh.primitives[k];
  auto attribute = [&](const std::string& name) {
    const auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  };
  const int set =
      valid_index(p.material, texcoord_) ? texcoord_[static_cast<std::size_t>(p.material)] : 0;
  return PrimitiveKey{p.mode,
                      p.material,
                      attribute("POSITION"),
                      attribute("NORMAL"),
                      attribute(fmt::format("TEXCOORD_{}", set)),
                      attribute("COLOR_0"),
                      p.indices};
}

void Loader::count_accessor_uses() {
  std::set<PrimitiveKey> seen;
  for (std::size_t m = 0; m < gltf_.meshes.size(); ++m)
    for (std::size_t k = 0; k < gltf_.meshes[m].primitives.size(); ++k) {
      // A shared primitive reads its accessors once, one of storey's merged ones each time.
      const bool shared = primitive_key(gltf_.meshes[m], static_cast<int>(m), k).has_value();
      const PrimitiveKey key = *primitive_key(gltf_.meshes[m], -1, k);
      if (shared && !seen.insert(key).second) continue;
      for (int accessor : {std::get<2>(key), std::get<3>(key), std::get<4>(key), std::get<5>(key),
                           std::get<6>(key)})
        if (accessor >= 0) ++accessor_uses_[accessor];
    }
}

const std::vector<int>& Loader::mesh_primitives(int mesh) {
  auto it = mesh_cache_.find(mesh);
  if (it != mesh_cache_.end()) return it->second;
  std::vector<int>& list = mesh_cache_[mesh];
  const tinygltf::Mesh& m = gltf_.meshes[static_cast<std::size_t>(mesh)];
  for (std::size_t k = 0; k < m.primitives.size() && !over_budget_; ++k) {
    const std::optional<PrimitiveKey> key = primitive_key(m, mesh, k);
    if (key) {
      if (const auto hit = primitive_cache_.find(*key); hit != primitive_cache_.end()) {
        if (hit->second >= 0) list.push_back(hit->second);
        continue;
      }
    }
    Primitive p;
    int index = -1;
    if (convert_primitive(m, mesh, k, &p)) {
      index = static_cast<int>(model_.primitives.size());
      model_.primitives.push_back(std::move(p));
      list.push_back(index);
    }
    if (key) primitive_cache_[*key] = index;
  }
  return list;
}

bool Loader::convert_primitive(const tinygltf::Mesh& mesh, int mesh_index, std::size_t k,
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
  const Floats pos = floats(position->second, 3, what.c_str());
  if (!pos) return false;
  const std::size_t n = pos->size() / 3;
  Floats nrm, uv, col;
  if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end())
    if (!(nrm = floats(it->second, 3, what.c_str()))) return false;
  out->material = p.material;
  if (p.material >= static_cast<int>(model_.materials.size())) {
    error(fmt::format("{}: material {} does not exist", what, p.material));
    return false;
  }
  const int set = p.material >= 0 ? texcoord_[static_cast<std::size_t>(p.material)] : 0;
  if (auto it = p.attributes.find(fmt::format("TEXCOORD_{}", set)); it != p.attributes.end())
    if (!(uv = floats(it->second, 2, what.c_str()))) return false;
  std::size_t color_components = 0;  // 3 (RGB) or 4 (RGBA)
  if (auto it = p.attributes.find("COLOR_0"); it != p.attributes.end()) {
    if (!valid_index(it->second, gltf_.accessors)) {
      error(fmt::format("{}: accessor {} does not exist", what, it->second));
      return false;
    }
    const int comps = tinygltf::GetNumComponentsInType(
        static_cast<std::uint32_t>(gltf_.accessors[static_cast<std::size_t>(it->second)].type));
    if (comps == 3 || comps == 4) {
      if (!(col = floats(it->second, comps, what.c_str()))) return false;
      color_components = static_cast<std::size_t>(comps);
    }
  }
  // Attributes with another count than POSITION's are not used.
  if (col && col->size() != n * color_components) col.reset();
  if (uv && uv->size() != n * 2) uv.reset();
  const bool flat = !nrm || nrm->size() != n * 3;  // no normals: flat shading, as the spec says
  std::vector<std::uint32_t> indices;
  if (p.indices >= 0) {
    if (!read_indices(p.indices, &indices)) return false;
  } else {
    if (!charge(std::uint64_t{n} * sizeof(std::uint32_t), what)) return false;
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
    if (indices.size() > 2) {
      if (!charge(std::uint64_t{indices.size() - 2} * 3 * sizeof(std::uint32_t), what))
        return false;
      list.reserve((indices.size() - 2) * 3);
    }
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
  // storey's merged layout: element nodes name index ranges of this primitive.
  std::vector<float> vertex_kind;
  if (auto it = merged_ranges_.find({mesh_index, static_cast<int>(k)});
      it != merged_ranges_.end() && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      p.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    if (!charge(std::uint64_t{n} * sizeof(float), what)) return false;
    vertex_kind.assign(n, 0.0f);
    for (const MergedRange& r : it->second) {
      const auto kind = static_cast<float>(kind_index(r.kind) + 1);
      if (r.first >= indices.size()) continue;
      const std::size_t end = r.first + std::min(r.count, indices.size() - r.first);
      for (std::size_t i = r.first; i < end; ++i) vertex_kind[indices[i]] = kind;
    }
  }
  // The drawn vertices and indices, within the budget before they are allocated.
  const std::size_t drawn = flat ? indices.size() : n;
  constexpr std::size_t kVertexBytes = Primitive::kFloatsPerVertex * sizeof(float);
  if (!charge(std::uint64_t{drawn} * kVertexBytes +
                  (flat ? std::uint64_t{indices.size()} * sizeof(std::uint32_t) : 0),
              what))
    return false;
  out->vertices.reserve(drawn * Primitive::kFloatsPerVertex);
  const std::vector<float>& position_of = *pos;
  auto emit = [&](std::size_t v, const Eigen::Vector3f& normal) {
    const float* c = col ? &(*col)[v * color_components] : nullptr;
    out->vertices.insert(
        out->vertices.end(),
        {position_of[v * 3], position_of[v * 3 + 1], position_of[v * 3 + 2], normal.x(), normal.y(),
         normal.z(), uv ? (*uv)[v * 2] : 0.0f, uv ? (*uv)[v * 2 + 1] : 0.0f, c ? c[0] : 1.0f,
         c ? c[1] : 1.0f, c ? c[2] : 1.0f, c && color_components == 4 ? c[3] : 1.0f,
         vertex_kind.empty() ? 0.0f : vertex_kind[v]});
    out->bounds.extend(
        Eigen::Vector3f(position_of[v * 3], position_of[v * 3 + 1], position_of[v * 3 + 2]));
  };
  if (flat) {
    out->indices.reserve(indices.size());
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
      const Eigen::Map<const Eigen::Vector3f> a(&position_of[std::size_t{indices[t]} * 3]),
          b(&position_of[std::size_t{indices[t + 1]} * 3]),
          c(&position_of[std::size_t{indices[t + 2]} * 3]);
      const Eigen::Vector3f normal = (b - a).cross(c - a).normalized();
      for (int j = 0; j < 3; ++j) {
        emit(indices[t + static_cast<std::size_t>(j)], normal);
        out->indices.push_back(static_cast<std::uint32_t>(out->indices.size()));
      }
    }
  } else {
    for (std::size_t v = 0; v < n; ++v)
      emit(v, Eigen::Vector3f((*nrm)[v * 3], (*nrm)[v * 3 + 1], (*nrm)[v * 3 + 2]));
    out->indices = std::move(indices);
  }
  return !out->indices.empty();
}

}  // namespace detail

std::size_t Model::triangle_count() const {
  std::size_t total = 0;
  for (const Instance& i : instances)
    total += primitives[static_cast<std::size_t>(i.primitive)].indices.size() / 3;
  return total;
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

// Where JSON first nests arrays and objects deeper than max_depth (strings skipped), or nullopt:
// tinygltf turns the JSON into its values by recursion, a level a call, and a file nested 20,000
// deep overflowed the stack.
std::optional<std::size_t> too_deep(std::string_view json, int max_depth) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<Model> load_model_from_memory(std::string_view bytes,
                                            const std::filesystem::path& base_directory,
                                            const std::string& name,
                                            const LoadModelOptions& options,
                                            DiagnosticList& diagnostics) {
  if (bytes.size() > 0xffffffffu) {
    diagnostics.error({name, 0, 0}, "file is larger than 4 GiB");
    return std::nullopt;
  }
  const bool binary = bytes.size() >= 4 && bytes.substr(0, 4) == "glTF";
  std::string_view json = bytes;
  if (binary) {
    if (const std::optional<std::string> why = glb_container_error(bytes)) {
      diagnostics.error({name, 0, 0}, "not a readable glTF 2.0 GLB: " + *why);
      return std::nullopt;
    }
    json = bytes.substr(20, read_le32(bytes, 12));
  }
  const char* const what = binary ? "GLB" : "file";
  if (const std::optional<std::size_t> at = too_deep(json, options.max_json_depth)) {
    diagnostics.error({name, 0, 0},
                      fmt::format("not a readable glTF 2.0 {}: its JSON nests arrays and objects "
                                  "more than {} deep (at byte {} of the JSON; the loader's "
                                  "max_json_depth)",
                                  what, options.max_json_depth, *at));
    return std::nullopt;
  }
  tinygltf::Model gltf;
  tinygltf::TinyGLTF loader;
  detail::LoadContext context;
  context.gltf = &gltf;
  context.base = base_directory;
  context.external_files = options.external_files;
  context.allow_outside_uris = options.allow_outside_uris;
  context.input_bytes = bytes.size();
  context.max_image_pixels = options.max_image_pixels;
  context.max_total_image_pixels = options.max_total_image_pixels;
  loader.SetImageLoader(detail::decode_image, &context);
  loader.SetFsCallbacks(detail::file_callbacks(&context));
  std::string err, warn;
  // The base directory is the callbacks' (LoadContext::base): tinygltf would also look in the
  // working directory.
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&gltf, &err, &warn,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), "")
             : loader.LoadASCIIFromString(&gltf, &err, &warn, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), "");
  if (!context.errors.empty()) {
    // In storey's words, and also where tinygltf only warns (an image it could not read).
    for (const std::string& e : context.errors) diagnostics.error({name, 0, 0}, e);
    return std::nullopt;
  }
  if (!ok) {
    std::string message = err.empty() ? warn : err;
    while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
      message.pop_back();
    for (char& c : message)
      if (c == '\n') c = ';';
    diagnostics.error({name, 0, 0}, fmt::format("not a readable glTF 2.0 {}: {}", what,
                                                message.empty() ? "parse failed" : message));
    return std::nullopt;
  }
  Model model;
  detail::Loader l(gltf, name, diagnostics);
  if (!l.load(options, context.input_bytes, &model)) return std::nullopt;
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
