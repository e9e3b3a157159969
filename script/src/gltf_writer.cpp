// glTF 2.0 encoding of a built scene: the document, its nodes (with the elements' extras written
// as text) and cameras, the .glb container and the files; meshes and the binary buffer are
// encoded in gltf_buffers.cpp, the cameras' keyframes in camera_keys.cpp.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "build.hpp"
#include "gltf_encoder.hpp"
#include "params.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/compile.hpp"

namespace storey::script {
namespace {

using detail::BuiltScene;
using Json = nlohmann::ordered_json;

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

}  // namespace

namespace detail {

GltfAsset GltfEncoder::run() {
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

int GltfEncoder::add_node(NodeRecord node, int parent) {
  nodes_.push_back(std::move(node));
  const int index = static_cast<int>(nodes_.size()) - 1;
  if (parent >= 0) nodes_[parent].children.push_back(index);
  return index;
}

std::string GltfEncoder::nodes_json() const {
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

void GltfEncoder::add_levels() {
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

GltfEncoder::NodeRecord GltfEncoder::element_node(const ElementGeometry& g) {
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

void GltfEncoder::add_element_nodes() {
  for (const ElementGeometry& g : built_.geometries) {
    NodeRecord node = element_node(g);
    if (g.mesh) node.mesh = mesh_for(g);
    add_node(std::move(node), level_nodes_.at(g.level));
  }
}

void GltfEncoder::add_cameras() {
  for (const Element& e : scene_.elements()) {
    if (e.kind() != "view" && e.kind() != "path") continue;
    const std::vector<CameraKey> keys = camera_keys(scene_, e);
    cameras_.push_back(
        {{"name", e.id()},
         {"type", "perspective"},
         {"perspective", {{"yfov", detail::number(e, "fov")}, {"znear", 0.05}, {"zfar", 1000.0}}}});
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

}  // namespace detail

std::optional<GltfAsset> compile_scene(const Scene& scene, const CompileOptions& options,
                                       DiagnosticList& diagnostics) {
  BuiltScene built;
  if (!detail::build_scene(scene, &built, diagnostics, options.progress)) return std::nullopt;
  return detail::GltfEncoder(scene, built, options).run();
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

bool write_gltf(const GltfAsset& asset, const std::filesystem::path& path,
                DiagnosticList& diagnostics) {
  const SourceLocation at{path.string(), 0, 0};
  const std::string ext = path.extension().string();
  std::string why;
  if (ext == ".glb") {
    if (glb_size(asset) > 0xFFFFFFFFULL) {
      diagnostics.error(at,
                        "the scene is larger than the 4 GiB a .glb can hold; write a .gltf "
                        "instead");
      return false;
    }
    if (write_file_atomically(path, encode_glb(asset), &why)) return true;
    diagnostics.io_error(at, why);
    return false;
  }
  if (ext != ".gltf") {
    diagnostics.error(at, "the output must end in .glb or .gltf");
    return false;
  }
  // .gltf: the JSON names its .bin beside it; the .bin is written first so that a complete
  // .gltf never points at a missing buffer.
  std::filesystem::path bin_path = path;
  bin_path.replace_extension(".bin");
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(asset.json);
  if (!asset.bin.empty()) {
    doc["buffers"][0]["uri"] = bin_path.filename().string();
    if (!write_file_atomically(bin_path, asset.bin, &why)) {
      diagnostics.io_error({bin_path.string(), 0, 0}, why);
      return false;
    }
  }
  if (!write_file_atomically(path, doc.dump(2), &why)) {
    diagnostics.io_error(at, why);
    std::error_code ec;
    std::filesystem::remove(bin_path, ec);
    return false;
  }
  return true;
}

}  // namespace storey::script
