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

bool Loader::load(const LoadModelOptions& options, Model* out) {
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

const std::vector<int>& Loader::mesh_primitives(int mesh) {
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
      const Eigen::Map<const Eigen::Vector3f> a(&pos[indices[t] * 3]), b(&pos[indices[t + 1] * 3]),
          c(&pos[indices[t + 2] * 3]);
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

}  // namespace

std::optional<Model> load_model_from_memory(std::string_view bytes,
                                            const std::filesystem::path& base_directory,
                                            const std::string& name,
                                            const LoadModelOptions& options,
                                            DiagnosticList& diagnostics) {
  tinygltf::Model gltf;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(detail::decode_image, &gltf);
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
  detail::Loader l(gltf, name, diagnostics);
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
