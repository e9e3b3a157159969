#include "storey/renderer/model.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>

#include "renderer_test_util.hpp"
#include "storey/core/file_io.hpp"

namespace storey::renderer {
namespace {

namespace fs = std::filesystem;
using testing::shared_data;

#define REQUIRE_SHARED(path)          \
  if (!fs::exists(shared_data(path))) \
  GTEST_SKIP() << shared_data(path) << " is missing (../shared/data is needed)"

std::optional<Model> load(const std::string& path, DiagnosticList* diagnostics) {
  return load_model(path, {}, *diagnostics);
}

// A glTF with one buffer as a data URI: 4 positions of a unit quad in the z = 0 plane.
std::string quad_gltf(const std::string& extra_top_level = "",
                      const std::string& primitive = R"("attributes": {"POSITION": 0})",
                      const std::string& node = R"("mesh": 0)") {
  // 4 float3 positions (48 bytes): (0,0,0) (1,0,0) (1,1,0) (0,1,0), base64.
  const std::string data = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAACAPwAAgD8AAAAAAAAAAAAAgD8AAAAA";
  return R"({"asset": {"version": "2.0"},)" + extra_top_level +
         R"("buffers": [{"byteLength": 48, "uri": "data:application/octet-stream;base64,)" + data +
         R"("}],
  "bufferViews": [{"buffer": 0, "byteLength": 48}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "meshes": [{"primitives": [{)" +
         primitive + R"(}]}],
  "nodes": [{)" +
         node + R"(}],
  "scenes": [{"nodes": [0]}], "scene": 0})";
}

TEST(Model, LoadsAnEmbeddedGltf) {
  REQUIRE_SHARED("gltf/Box-glTF-Embedded/Box.gltf");
  DiagnosticList d;
  auto m = load(shared_data("gltf/Box-glTF-Embedded/Box.gltf"), &d);
  ASSERT_TRUE(m) << d.to_string();
  EXPECT_EQ(m->triangle_count(), 12u);
  EXPECT_EQ(m->materials.size(), 1u);
  // Box.gltf's root node holds a matrix that turns z up into y up.
  EXPECT_NEAR(m->bounds.sizes().y(), 1.0f, 1e-5f);
}

TEST(Model, GlbAndGltfWithExternalFilesGiveTheSameModel) {
  REQUIRE_SHARED("gltf/BoxTextured.glb");
  DiagnosticList d;
  auto glb = load(shared_data("gltf/BoxTextured.glb"), &d);
  auto gltf = load(shared_data("gltf/BoxTextured-glTF/BoxTextured.gltf"), &d);
  ASSERT_TRUE(glb && gltf) << d.to_string();
  EXPECT_EQ(glb->triangle_count(), gltf->triangle_count());
  ASSERT_EQ(glb->textures.size(), 1u);
  ASSERT_EQ(gltf->textures.size(), 1u);
  EXPECT_EQ(glb->textures[0].rgba, gltf->textures[0].rgba);
  EXPECT_GT(glb->textures[0].width, 0);
  EXPECT_EQ(glb->materials[0].base_color_texture, 0);
}

TEST(Model, LoadsTheDuckAndBadNormals) {
  REQUIRE_SHARED("gltf/Duck.glb");
  DiagnosticList d;
  auto duck = load(shared_data("gltf/Duck.glb"), &d);
  ASSERT_TRUE(duck) << d.to_string();
  EXPECT_GT(duck->triangle_count(), 4000u);
  EXPECT_EQ(duck->textures.size(), 1u);
  auto bad = load(shared_data("gltf/BoxBadNormals.glb"), &d);
  ASSERT_TRUE(bad) << d.to_string();
  EXPECT_GT(bad->triangle_count(), 0u);
}

TEST(Model, NonIndexedPrimitiveWithoutNormalsGetsFlatNormals) {
  DiagnosticList d;
  // Triangle fan (mode 6) over the 4 quad corners: 2 triangles, no indices, no normals.
  auto m = load_model_from_memory(quad_gltf("", R"("attributes": {"POSITION": 0}, "mode": 6)"), ".",
                                  "quad.gltf", {}, d);
  ASSERT_TRUE(m) << d.to_string();
  ASSERT_EQ(m->triangle_count(), 2u);
  const Primitive& p = m->primitives[0];
  for (std::size_t v = 0; v < p.vertex_count(); ++v)
    EXPECT_FLOAT_EQ(p.vertices[v * Primitive::kFloatsPerVertex + 5], 1.0f);  // normal +z
}

TEST(Model, NodeMatricesAndHierarchiesArePlacedInTheWorld) {
  DiagnosticList d;
  const std::string nodes = R"("children": [1], "translation": [10, 0, 0]}, {"mesh": 0,
      "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 0,5,0,1])";
  auto m = load_model_from_memory(
      quad_gltf("", R"("attributes": {"POSITION": 0}, "mode": 6)", nodes), ".", "quad.gltf", {}, d);
  ASSERT_TRUE(m) << d.to_string();
  ASSERT_EQ(m->instances.size(), 1u);
  EXPECT_NEAR(m->bounds.min().x(), 10.0f, 1e-5f);
  EXPECT_NEAR(m->bounds.max().x(), 12.0f, 1e-5f);
  EXPECT_NEAR(m->bounds.min().y(), 5.0f, 1e-5f);
}

TEST(Model, RequiredExtensionsThatAreNotSupportedAreAClearError) {
  DiagnosticList d;
  auto m = load_model_from_memory(quad_gltf(R"("extensionsUsed": ["KHR_draco_mesh_compression"],
                   "extensionsRequired": ["KHR_draco_mesh_compression"],)"),
                                  ".", "draco.gltf", {}, d);
  EXPECT_FALSE(m);
  EXPECT_NE(d.to_string().find("draco.gltf: error: required extension KHR_draco_mesh_compression"),
            std::string::npos)
      << d.to_string();
}

TEST(Model, UnlitAndTextureTransformAreRead) {
  DiagnosticList d;
  auto m = load_model_from_memory(
      quad_gltf(R"("extensionsUsed": ["KHR_materials_unlit"],
                   "materials": [{"extensions": {"KHR_materials_unlit": {}},
                                  "alphaMode": "MASK", "alphaCutoff": 0.25,
                                  "doubleSided": true}],)",
                R"("attributes": {"POSITION": 0}, "mode": 6, "material": 0)"),
      ".", "unlit.gltf", {}, d);
  ASSERT_TRUE(m) << d.to_string();
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_TRUE(m->materials[0].unlit);
  EXPECT_EQ(m->materials[0].alpha_mode, AlphaMode::kMask);
  EXPECT_FLOAT_EQ(m->materials[0].alpha_cutoff, 0.25f);
  EXPECT_TRUE(m->materials[0].double_sided);
}

namespace {

void append_le32(std::string* out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

// A GLB whose BIN chunk claims `claimed` bytes but carries `carried`, its JSON the asset, the
// buffer and `more` (members of the top-level object, with a leading comma).
std::string glb_with_bin_chunk(std::uint32_t claimed, std::uint32_t carried,
                               const std::string& more = "") {
  std::string json = fmt::format(
      R"({{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{}}}]{}}})", claimed, more);
  while (json.size() % 4 != 0) json.push_back(' ');
  std::string glb = "glTF";
  append_le32(&glb, 2);
  append_le32(&glb, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + carried));
  append_le32(&glb, static_cast<std::uint32_t>(json.size()));
  append_le32(&glb, 0x4E4F534Au);
  glb += json;
  append_le32(&glb, claimed);
  append_le32(&glb, 0x004E4942u);
  glb.append(carried, '\0');
  return glb;
}

}  // namespace

TEST(Model, GlbChunksThatRunPastTheFileAreErrors) {
  // A BIN chunk 8 bytes longer than the file: tinygltf's own check misses this one.
  DiagnosticList d;
  EXPECT_FALSE(load_model_from_memory(glb_with_bin_chunk(16, 8), ".", "short.glb", {}, d));
  EXPECT_NE(d.to_string().find("short.glb: error: not a readable glTF 2.0 GLB: the BIN chunk runs "
                               "past the end of the file"),
            std::string::npos)
      << d.to_string();
  // The same file, whole, loads (an empty model is still a model).
  DiagnosticList whole;
  load_model_from_memory(glb_with_bin_chunk(16, 16), ".", "whole.glb", {}, whole);
  EXPECT_EQ(whole.to_string().find("BIN chunk"), std::string::npos) << whole.to_string();
  // A header that claims more bytes than there are, and a cut chunk header.
  std::string longer = glb_with_bin_chunk(16, 16);
  longer[8] = static_cast<char>(0x7f);
  DiagnosticList d2;
  EXPECT_FALSE(load_model_from_memory(longer, ".", "long.glb", {}, d2));
  EXPECT_NE(d2.to_string().find("the header says"), std::string::npos) << d2.to_string();
  std::string cut = glb_with_bin_chunk(16, 16);
  cut.resize(cut.size() - 16 - 4);
  cut[8] = static_cast<char>(cut.size() & 0xff);
  cut[9] = static_cast<char>((cut.size() >> 8) & 0xff);
  DiagnosticList d3;
  EXPECT_FALSE(load_model_from_memory(cut, ".", "cut.glb", {}, d3));
  EXPECT_NE(d3.to_string().find("a chunk header is cut short"), std::string::npos)
      << d3.to_string();
}

// tinygltf hands an image's bufferView to the decoder without checking it against its buffer:
// one that runs past the buffer is an error, not a read beyond it (found by fuzz_gltf in CI).
TEST(Model, AnImageWhoseBufferViewRunsPastItsBufferIsAnError) {
  const auto glb = [](int offset, int length) {
    return glb_with_bin_chunk(
        16, 16,
        fmt::format(R"(,"bufferViews":[{{"buffer":0,"byteOffset":{},"byteLength":{}}}],)"
                    R"("images":[{{"bufferView":0,"mimeType":"image/png"}}])",
                    offset, length));
  };
  for (const auto& [offset, length] : {std::pair{8, 100}, std::pair{20, 4}, std::pair{0, 17}}) {
    DiagnosticList d;
    EXPECT_FALSE(load_model_from_memory(glb(offset, length), ".", "view.glb", {}, d));
    EXPECT_NE(d.to_string().find("view.glb: error: not a readable glTF 2.0 GLB: image 0 ('')"
                                 ": its bufferView 0 lies outside its buffer"),
              std::string::npos)
        << d.to_string();
  }
  // A view inside the buffer reaches the decoder, which finds no image in 16 zero bytes.
  DiagnosticList inside;
  EXPECT_FALSE(load_model_from_memory(glb(0, 16), ".", "view.glb", {}, inside));
  EXPECT_NE(inside.to_string().find("cannot be decoded"), std::string::npos) << inside.to_string();
}

TEST(Model, MissingCorruptAndTruncatedFilesAreErrors) {
  DiagnosticList d;
  EXPECT_FALSE(load("/nonexistent/model.glb", &d));
  EXPECT_NE(d.to_string().find("/nonexistent/model.glb: error:"), std::string::npos);
  const fs::path dir = fs::temp_directory_path() / "storey_model_test";
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "corrupt.glb", "glTF\x02\0\0\0garbage", &why));
  DiagnosticList d2;
  EXPECT_FALSE(load((dir / "corrupt.glb").string(), &d2));
  EXPECT_NE(d2.to_string().find("corrupt.glb: error: not a readable glTF 2.0 GLB"),
            std::string::npos)
      << d2.to_string();
  ASSERT_TRUE(write_file_atomically(dir / "junk.gltf", "{not json", &why));
  DiagnosticList d3;
  EXPECT_FALSE(load((dir / "junk.gltf").string(), &d3));
  EXPECT_NE(d3.to_string().find("junk.gltf: error:"), std::string::npos);
  // An accessor that runs past its buffer.
  std::string broken = quad_gltf();
  broken.replace(broken.find("\"count\": 4"), 10, "\"count\": 9");
  DiagnosticList d4;
  EXPECT_FALSE(load_model_from_memory(broken, ".", "short.gltf", {}, d4));
  EXPECT_NE(d4.to_string().find("short.gltf: error:"), std::string::npos) << d4.to_string();
  // A count so large that stride * count would overflow: an error, not a huge allocation.
  std::string huge = quad_gltf();
  huge.replace(huge.find("\"count\": 4"), 10, "\"count\": 4611686018427387904");
  DiagnosticList d5;
  EXPECT_FALSE(load_model_from_memory(huge, ".", "huge.gltf", {}, d5));
  EXPECT_NE(d5.to_string().find("huge.gltf: error:"), std::string::npos) << d5.to_string();
}

TEST(Model, AMissingTextureIsAnError) {
  REQUIRE_SHARED("gltf/BoxTextured-glTF/BoxTextured.gltf");
  const fs::path dir = fs::temp_directory_path() / "storey_missing_texture";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"BoxTextured.gltf", "BoxTextured0.bin"})
    fs::copy_file(shared_data(std::string("gltf/BoxTextured-glTF/") + f), dir / f);
  DiagnosticList d;
  EXPECT_FALSE(load((dir / "BoxTextured.gltf").string(), &d));
  EXPECT_NE(d.to_string().find("BoxTextured.gltf: error:"), std::string::npos) << d.to_string();
  EXPECT_NE(d.to_string().find("CesiumLogoFlat.png"), std::string::npos) << d.to_string();
}

TEST(Model, StoreyKindsComeFromNodeExtras) {
  auto m = testing::model_from_script(
      "add wall w from=(0, 0) to=(4, 0)\nadd desk d at=(1, 1)\nnavigate view v at=(0, -3, 1.6) "
      "look_at=(2, 0, 1)\n");
  ASSERT_TRUE(m);
  std::set<std::string> kinds(m->kinds.begin(), m->kinds.end());
  EXPECT_TRUE(kinds.count("wall"));
  EXPECT_TRUE(kinds.count("desk"));
  for (const Instance& i : m->instances)
    EXPECT_NE(m->kinds[static_cast<std::size_t>(i.kind)], "other");
  ASSERT_EQ(m->cameras.size(), 1u);
}

}  // namespace
}  // namespace storey::renderer
