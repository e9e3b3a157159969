#include "storey/renderer/model.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <sys/stat.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "renderer_test_util.hpp"
#include "scratch_path.hpp"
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
  const fs::path dir = storey::scratch_path("storey_model_test");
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
  const fs::path dir = storey::scratch_path("storey_missing_texture");
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"BoxTextured.gltf", "BoxTextured0.bin"})
    fs::copy_file(shared_data(std::string("gltf/BoxTextured-glTF/") + f), dir / f);
  DiagnosticList d;
  EXPECT_FALSE(load((dir / "BoxTextured.gltf").string(), &d));
  EXPECT_NE(d.to_string().find("BoxTextured.gltf: error:"), std::string::npos) << d.to_string();
  EXPECT_NE(d.to_string().find("CesiumLogoFlat.png"), std::string::npos) << d.to_string();
}

// Hostile and broken input (issue 18): each limit refuses an absurd file with a message naming
// it, before the memory is allocated, and each file rule is kept whatever the URI says.
namespace {

std::string base64(std::string_view bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::uint32_t crc32(std::string_view bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (char b : bytes) {
    c ^= static_cast<unsigned char>(b);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void append_be32(std::string* out, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}

void append_png_chunk(std::string* png, const std::string& type, const std::string& data) {
  append_be32(png, static_cast<std::uint32_t>(data.size()));
  *png += type + data;
  append_be32(png, crc32(type + data));
}

// A PNG whose header (with a right CRC) says width x height, with no pixel data after it.
std::string png_header(std::uint32_t width, std::uint32_t height) {
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  append_be32(&ihdr, width);
  append_be32(&ihdr, height);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB
  append_png_chunk(&png, "IHDR", ihdr);
  append_png_chunk(&png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));
  append_png_chunk(&png, "IEND", "");
  return png;
}

// A real width x height PNG, grey.
std::string png_image(int width, int height) {
  std::vector<std::uint8_t> encoded;
  cv::imencode(".png", cv::Mat(height, width, CV_8UC3, cv::Scalar(128, 128, 128)), encoded);
  return std::string(encoded.begin(), encoded.end());
}

// The quad with a textured material whose image is each of `images` (as data URIs).
std::string textured_quad(const std::vector<std::string>& images) {
  std::string list, textures;
  for (std::size_t i = 0; i < images.size(); ++i) {
    list +=
        fmt::format(R"({}{{"uri": "data:image/png;base64,{}"}})", i ? "," : "", base64(images[i]));
    textures += fmt::format(R"({}{{"source": {}}})", i ? "," : "", i);
  }
  return quad_gltf(fmt::format(R"("images": [{}], "textures": [{}],
      "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}],)",
                               list, textures),
                   R"("attributes": {"POSITION": 0}, "mode": 6, "material": 0)");
}

// The quad's glTF with its buffer in a file (uri as given) and the buffer written beside it.
std::string quad_with_buffer_uri(const std::string& uri) {
  std::string gltf = quad_gltf();
  const std::size_t from = gltf.find("\"uri\": \"") + 8;
  gltf.replace(from, gltf.find('"', from) - from, uri);
  return gltf;
}

std::string quad_bytes() {
  std::string bytes;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f})
    bytes.append(reinterpret_cast<const char*>(&v), 4);
  return bytes;
}

}  // namespace

TEST(Model, JsonNestedDeeperThanTheLimitIsAnErrorNotAStackOverflow) {
  const auto nested = [](int depth) {
    return quad_gltf(R"("extras": )" + std::string(static_cast<std::size_t>(depth), '[') +
                     std::string(static_cast<std::size_t>(depth), ']') + ",");
  };
  DiagnosticList d;
  EXPECT_FALSE(load_model_from_memory(nested(20000), ".", "deep.gltf", {}, d));
  EXPECT_NE(d.to_string().find("deep.gltf: error: not a readable glTF 2.0 file: its JSON nests "
                               "arrays and objects more than 256 deep"),
            std::string::npos)
      << d.to_string();
  // Brackets in strings do not count; 200 levels are read.
  DiagnosticList ok;
  EXPECT_TRUE(
      load_model_from_memory(quad_gltf(R"("extras": {"a": ")" + std::string(5000, '[') + R"("},)"),
                             ".", "strings.gltf", {}, ok))
      << ok.to_string();
  EXPECT_TRUE(load_model_from_memory(nested(200), ".", "deep.gltf", {}, ok)) << ok.to_string();
  // The limit is the loader's option.
  LoadModelOptions options;
  options.max_json_depth = 100;
  DiagnosticList d2;
  EXPECT_FALSE(load_model_from_memory(nested(200), ".", "deep.gltf", options, d2));
  EXPECT_NE(d2.to_string().find("more than 100 deep"), std::string::npos) << d2.to_string();
}

// 50 meshes whose primitives read the same accessors: one Primitive, drawn by 50 instances.
std::string fifty_meshes(const std::string& accessor) {
  std::string meshes, nodes, roots;
  for (int i = 0; i < 50; ++i) {
    meshes +=
        fmt::format(R"({}{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}})", i ? "," : "");
    nodes += fmt::format(R"({}{{"mesh": {}, "translation": [{}, 0, 0]}})", i ? "," : "", i, i);
    roots += fmt::format("{}{}", i ? "," : "", i);
  }
  return fmt::format(R"({{"asset": {{"version": "2.0"}},
  "buffers": [{{"byteLength": 48, "uri": "data:application/octet-stream;base64,{}"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 48}}],
  "accessors": [{}], "meshes": [{}], "nodes": [{}], "scenes": [{{"nodes": [{}]}}]}})",
                     base64(quad_bytes()), accessor, meshes, nodes, roots);
}

TEST(Model, AccessorsSharedByManyMeshesAreDecodedOnce) {
  DiagnosticList d;
  auto m = load_model_from_memory(
      fifty_meshes(R"({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"})"), ".",
      "shared.gltf", {}, d);
  ASSERT_TRUE(m) << d.to_string();
  EXPECT_EQ(m->primitives.size(), 1u);
  EXPECT_EQ(m->instances.size(), 50u);
  EXPECT_EQ(m->triangle_count(), 50u);
  EXPECT_NEAR(m->bounds.max().x(), 50.0f, 1e-5f);
}

TEST(Model, AnAbsurdAccessorIsRefusedBeforeItIsDecoded) {
  // 2^24 vertices without data in a 3 KB file: 192 MiB as floats, 832 MiB drawn, 50 times over
  // before accessors were shared; now refused at the first allocation.
  DiagnosticList d;
  EXPECT_FALSE(load_model_from_memory(
      fifty_meshes(R"({"componentType": 5126, "count": 16777216, "type": "VEC3"})"), ".",
      "huge.gltf", {}, d));
  EXPECT_NE(d.to_string().find("huge.gltf: error: mesh '' primitive 0: accessor 0 (16777216 "
                               "elements): 192.0 MiB more would pass the limit of 64."),
            std::string::npos)
      << d.to_string();
  EXPECT_NE(d.to_string().find("(the loader's max_decoded_bytes)"), std::string::npos);
  EXPECT_EQ(d.error_count(), 1u) << d.to_string();
  // The budget is the loader's option: the quad needs 4 x 3 floats, then 6 drawn vertices.
  LoadModelOptions options;
  options.max_decoded_bytes = 100;
  DiagnosticList small;
  EXPECT_FALSE(load_model_from_memory(quad_gltf("", R"("attributes": {"POSITION": 0}, "mode": 6)"),
                                      ".", "quad.gltf", options, small));
  EXPECT_NE(small.to_string().find("the limit of 100 bytes"), std::string::npos)
      << small.to_string();
  options.max_decoded_bytes = 1000;
  DiagnosticList enough;
  EXPECT_TRUE(load_model_from_memory(quad_gltf("", R"("attributes": {"POSITION": 0}, "mode": 6)"),
                                     ".", "quad.gltf", options, enough))
      << enough.to_string();
}

TEST(Model, InstancesPastTheDrawnVertexLimitAreAnError) {
  LoadModelOptions options;
  options.max_drawn_vertices = 100;  // 50 instances of 3 vertices: 150
  DiagnosticList d;
  EXPECT_FALSE(load_model_from_memory(
      fifty_meshes(R"({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"})"), ".",
      "many.gltf", options, d));
  EXPECT_NE(d.to_string().find("pass the limit of 100 vertices drawn in all"), std::string::npos)
      << d.to_string();
}

TEST(Model, AccessorsMustLieInsideTheirViewsAndAttributesMatchPositions) {
  const auto with_accessor = [](const std::string& extra_view, const std::string& accessor) {
    std::string gltf = quad_gltf("", R"("attributes": {"POSITION": 0}, "mode": 6)");
    gltf.replace(gltf.find(R"("bufferViews": [{"buffer": 0, "byteLength": 48})"),
                 std::string(R"("bufferViews": [{"buffer": 0, "byteLength": 48})").size(),
                 R"("bufferViews": [{"buffer": 0, "byteLength": 48})" + extra_view);
    const std::size_t from = gltf.find(R"("accessors": [)") + 14;
    gltf.replace(from, gltf.find("}]", from) + 1 - from, accessor);
    return gltf;
  };
  const std::string broken[] = {
      // Past the view by its offset, by its stride, and a view past its buffer.
      with_accessor("", R"({"bufferView": 0, "byteOffset": 40, "componentType": 5126, "count": 4,
                        "type": "VEC3"})"),
      with_accessor(R"(, {"buffer": 0, "byteLength": 48, "byteStride": 16})",
                    R"({"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"})"),
      with_accessor(R"(, {"buffer": 0, "byteOffset": 40, "byteLength": 4294967295})",
                    R"({"bufferView": 1, "componentType": 5126, "count": 1, "type": "VEC3"})"),
      // Sparse: indices past their view, an index past the accessor, float indices.
      with_accessor("", R"({"componentType": 5126, "count": 4, "type": "VEC3", "sparse":
                        {"count": 2, "indices": {"bufferView": 0, "byteOffset": 44,
                         "componentType": 5125}, "values": {"bufferView": 0}}})"),
      with_accessor("", R"({"componentType": 5126, "count": 1, "type": "VEC3", "sparse":
                        {"count": 1, "indices": {"bufferView": 0, "byteOffset": 12,
                         "componentType": 5125}, "values": {"bufferView": 0}}})"),
      with_accessor("", R"({"componentType": 5126, "count": 4, "type": "VEC3", "sparse":
                        {"count": 1, "indices": {"bufferView": 0, "componentType": 5126},
                         "values": {"bufferView": 0}}})"),
  };
  for (const std::string& gltf : broken) {
    DiagnosticList d;
    EXPECT_FALSE(load_model_from_memory(gltf, ".", "broken.gltf", {}, d)) << gltf;
    EXPECT_NE(d.to_string().find("broken.gltf: error:"), std::string::npos) << d.to_string();
  }
  // A sparse accessor within its views: zeros, with element 1 set from the values.
  DiagnosticList d;
  auto m = load_model_from_memory(
      with_accessor(R"(, {"buffer": 0, "byteOffset": 0, "byteLength": 4})",
                    R"({"componentType": 5126, "count": 3, "type": "VEC3", "sparse":
                        {"count": 1, "indices": {"bufferView": 1, "componentType": 5121},
                         "values": {"bufferView": 0, "byteOffset": 24}}})"),
      ".", "sparse.gltf", {}, d);
  ASSERT_TRUE(m) << d.to_string();
  EXPECT_FLOAT_EQ(m->bounds.max().x(), 1.0f);
  EXPECT_FLOAT_EQ(m->bounds.max().y(), 1.0f);
  // COLOR_0 with fewer colours than positions is not used (it was read past its end).
  DiagnosticList c;
  std::string colors = quad_gltf("", R"("attributes": {"POSITION": 0, "COLOR_0": 1}, "mode": 6)");
  colors.replace(colors.find("\"min\""), 0,
                 "\"min\": [0, 0, 0], \"max\": [1, 1, 0]}, {\"bufferView\": 0, \"componentType\": "
                 "5126, \"count\": 1, \"type\": \"VEC3\", ");
  auto colored = load_model_from_memory(colors, ".", "colors.gltf", {}, c);
  ASSERT_TRUE(colored) << c.to_string();
  const Primitive& p = colored->primitives[0];
  for (std::size_t v = 0; v < p.vertex_count(); ++v)
    for (int k = 8; k < 12; ++k)
      EXPECT_FLOAT_EQ(p.vertices[v * Primitive::kFloatsPerVertex + static_cast<std::size_t>(k)],
                      1.0f);
}

TEST(Model, ImagesPastThePixelLimitsAreRefusedFromTheirHeader) {
  // 100000 x 100000 in the header: OpenCV's own assertion used to reach the user.
  DiagnosticList d;
  EXPECT_FALSE(
      load_model_from_memory(textured_quad({png_header(100000, 100000)}), ".", "big.gltf", {}, d));
  EXPECT_NE(d.to_string().find("big.gltf: error: not a readable glTF 2.0 file: image 0 ('') is "
                               "100000 x 100000 pixels, more than the limit of 268435456 pixels "
                               "for one image (the loader's max_image_pixels)"),
            std::string::npos)
      << d.to_string();
  // A header within the limits but no data behind it, and bytes that are no image at all.
  for (const std::string& image : {png_header(64, 64), std::string("BM not an image")}) {
    DiagnosticList bad;
    EXPECT_FALSE(load_model_from_memory(textured_quad({image}), ".", "bad.gltf", {}, bad));
    EXPECT_NE(bad.to_string().find("image 0 ('') cannot be decoded"), std::string::npos)
        << bad.to_string();
    EXPECT_EQ(bad.to_string().find("OpenCV"), std::string::npos) << bad.to_string();
  }
  // The limits are the loader's options; a real image within them is read.
  DiagnosticList ok;
  auto m = load_model_from_memory(textured_quad({png_image(4, 4)}), ".", "ok.gltf", {}, ok);
  ASSERT_TRUE(m) << ok.to_string();
  ASSERT_EQ(m->textures.size(), 1u);
  EXPECT_EQ(m->textures[0].rgba[0], 128);
  LoadModelOptions options;
  options.max_image_pixels = 15;
  DiagnosticList one;
  EXPECT_FALSE(
      load_model_from_memory(textured_quad({png_image(4, 4)}), ".", "ok.gltf", options, one));
  EXPECT_NE(one.to_string().find("is 4 x 4 pixels, more than the limit of 15"), std::string::npos)
      << one.to_string();
  options.max_image_pixels = 16;
  options.max_total_image_pixels = 19;
  DiagnosticList all;
  EXPECT_FALSE(load_model_from_memory(textured_quad({png_image(4, 4), png_image(2, 2)}), ".",
                                      "two.gltf", options, all));
  EXPECT_NE(all.to_string().find("image 1 ('') (2 x 2) would pass the limit of 19 pixels for all "
                                 "images"),
            std::string::npos)
      << all.to_string();
}

TEST(Model, UrisMayNotLeaveTheModelsFolder) {
  const fs::path dir = storey::scratch_path("storey_model_uris");
  fs::remove_all(dir);
  fs::create_directories(dir / "model" / "sub");
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "secret.bin", quad_bytes(), &why));
  ASSERT_TRUE(write_file_atomically(dir / "model" / "sub" / "quad data.bin", quad_bytes(), &why));
  fs::create_symlink(dir / "secret.bin", dir / "model" / "link.bin");
  const auto load_with = [&](const std::string& uri, const LoadModelOptions& options,
                             DiagnosticList* d) {
    const fs::path file = dir / "model" / "m.gltf";
    EXPECT_TRUE(write_file_atomically(file, quad_with_buffer_uri(uri), &why));
    return load_model(file, options, *d);
  };
  // Inside the folder, percent-decoded: read.
  DiagnosticList inside;
  EXPECT_TRUE(load_with("sub/quad%20data.bin", {}, &inside)) << inside.to_string();
  EXPECT_TRUE(load_with("./sub/../sub/quad%20data.bin", {}, &inside)) << inside.to_string();
  // '..', an absolute path, '..' percent-encoded, a link that leads out: refused.
  for (const std::string& uri : {std::string("../secret.bin"), (dir / "secret.bin").string(),
                                 std::string("%2E%2E/secret.bin"), std::string("link.bin")}) {
    DiagnosticList d;
    EXPECT_FALSE(load_with(uri, {}, &d)) << uri;
    EXPECT_NE(d.to_string().find("m.gltf: error: uri '"), std::string::npos) << d.to_string();
    EXPECT_NE(d.to_string().find("names a file outside the model's folder"), std::string::npos)
        << d.to_string();
    LoadModelOptions allowed;
    allowed.allow_outside_uris = true;
    DiagnosticList d2;
    EXPECT_TRUE(load_with(uri, allowed, &d2)) << uri << ": " << d2.to_string();
  }
  // URLs: never, not even when outside files are allowed.
  for (const std::string& uri :
       {"file://" + (dir / "secret.bin").string(), std::string("http://example.com/quad.bin")}) {
    LoadModelOptions allowed;
    allowed.allow_outside_uris = true;
    DiagnosticList d;
    EXPECT_FALSE(load_with(uri, allowed, &d)) << uri;
    EXPECT_NE(d.to_string().find("is a URL; only data: URIs and paths relative to the model are "
                                 "read"),
              std::string::npos)
        << d.to_string();
  }
  // An image URI is held to the same rules (tinygltf itself only warns and goes on).
  std::string image = textured_quad({png_image(2, 2)});
  const std::size_t from = image.find("data:image/png");
  image.replace(from, image.find('"', from) - from, "../secret.png");
  ASSERT_TRUE(write_file_atomically(dir / "secret.png", png_image(2, 2), &why));
  ASSERT_TRUE(write_file_atomically(dir / "model" / "i.gltf", image, &why));
  DiagnosticList d;
  EXPECT_FALSE(load_model(dir / "model" / "i.gltf", {}, d));
  EXPECT_NE(d.to_string().find("uri '../secret.png' names a file outside"), std::string::npos)
      << d.to_string();
}

TEST(Model, UrisNamingADirectoryOrAFifoAreClearErrors) {
  const fs::path dir = storey::scratch_path("storey_model_special_uris");
  fs::remove_all(dir);
  fs::create_directories(dir / "folder");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  std::string why;
  for (const auto& [uri, message] :
       {std::pair<std::string, std::string>{".", "is a directory, not a file"},
        {"folder", "is a directory, not a file"},
        {"fifo", "is not a regular file (a FIFO, a device or a socket)"}}) {
    ASSERT_TRUE(write_file_atomically(dir / "m.gltf", quad_with_buffer_uri(uri), &why));
    DiagnosticList d;
    EXPECT_FALSE(load_model(dir / "m.gltf", {}, d)) << uri;  // and no hang on the FIFO
    EXPECT_NE(d.to_string().find("m.gltf: error: uri '" + uri + "': "), std::string::npos)
        << d.to_string();
    EXPECT_NE(d.to_string().find(message), std::string::npos) << d.to_string();
  }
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
