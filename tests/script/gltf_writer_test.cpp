// The glTF writer: nodes per element with extras, levels as parents, shared meshes, cameras and
// path animations, the merged layout, determinism; read back with tinygltf and assimp.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <assimp/Importer.hpp>

#include <nlohmann/json.hpp>

#include "test_util.hpp"

namespace storey::script {
namespace {

using testing::compile;

constexpr const char* kScene = R"(add level L0 z=0 height=3
add level L1 z=-1
add wall w1 level=L0 from=(0,0) to=(5,0) material=brick
add door d1 wall=w1 offset=2 open=30
for i in 0..3
  add desk desk{i} level=L0 at=(i * 2, 3)
end
add box b level=L1 at=(1,1) size=(1,2,0.5)
navigate view v1 level=L0 at=(1,-3,1.6) look_at=(2,2,1)
navigate path p1 level=L0 speed=2 points=[(0,-2),(4,-2),(4,2)]
navigate start v1
)";

tinygltf::Model read_glb(const std::string& glb) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                              reinterpret_cast<const unsigned char*>(glb.data()),
                                              static_cast<unsigned>(glb.size()));
  EXPECT_TRUE(ok) << err << warn;
  return model;
}

int node_named(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(GltfWriter, OneNodePerElementUnderItsLevel) {
  const tinygltf::Model m = read_glb(encode_glb(compile(kScene)));
  const int root = node_named(m, "storey");
  ASSERT_GE(root, 0);
  const int l0 = node_named(m, "L0"), l1 = node_named(m, "L1");
  ASSERT_GE(l0, 0);
  ASSERT_GE(l1, 0);
  EXPECT_EQ(m.nodes[l1].translation, (std::vector<double>{0, 0, -1}));
  for (const char* id : {"w1", "d1", "desk0", "desk1", "desk2"}) {
    const int n = node_named(m, id);
    ASSERT_GE(n, 0) << id;
    EXPECT_NE(std::find(m.nodes[l0].children.begin(), m.nodes[l0].children.end(), n),
              m.nodes[l0].children.end())
        << id;
  }
  const int b = node_named(m, "b");
  EXPECT_NE(std::find(m.nodes[l1].children.begin(), m.nodes[l1].children.end(), b),
            m.nodes[l1].children.end());
  const tinygltf::Value& extras = m.nodes[node_named(m, "w1")].extras;
  EXPECT_EQ(extras.Get("kind").Get<std::string>(), "wall");
  EXPECT_EQ(extras.Get("id").Get<std::string>(), "w1");
  EXPECT_EQ(extras.Get("level").Get<std::string>(), "L0");
  EXPECT_EQ(extras.Get("params").Get("material").Get<std::string>(), "brick");
  EXPECT_DOUBLE_EQ(extras.Get("params").Get("height").GetNumberAsDouble(), 3.0);
  EXPECT_DOUBLE_EQ(
      m.nodes[node_named(m, "d1")].extras.Get("params").Get("open").GetNumberAsDouble(), 30.0);
}

TEST(GltfWriter, IdenticalElementsShareOneMesh) {
  const tinygltf::Model m = read_glb(encode_glb(compile(kScene)));
  EXPECT_EQ(m.nodes[node_named(m, "desk0")].mesh, m.nodes[node_named(m, "desk2")].mesh);
  EXPECT_NE(m.nodes[node_named(m, "desk0")].mesh, m.nodes[node_named(m, "b")].mesh);
}

TEST(GltfWriter, SameScriptSameBytes) {
  EXPECT_EQ(encode_glb(compile(kScene)), encode_glb(compile(kScene)));
  EXPECT_EQ(encode_glb(compile(kScene, GltfLayout::kMerged)),
            encode_glb(compile(kScene, GltfLayout::kMerged)));
}

TEST(GltfWriter, MaterialsAreMetallicRoughnessWithEmbeddedTextures) {
  const tinygltf::Model m = read_glb(encode_glb(compile(kScene)));
  bool brick = false;
  for (const tinygltf::Material& mat : m.materials) {
    if (mat.name != "brick") continue;
    brick = true;
    ASSERT_GE(mat.pbrMetallicRoughness.baseColorTexture.index, 0);
    const tinygltf::Image& image =
        m.images[m.textures[mat.pbrMetallicRoughness.baseColorTexture.index].source];
    EXPECT_EQ(image.mimeType, "image/png");
    EXPECT_GE(image.bufferView, 0);
    EXPECT_EQ(image.width, 256);
  }
  EXPECT_TRUE(brick);
}

TEST(GltfWriter, ViewsAreCamerasAndPathsAreAnimations) {
  const tinygltf::Model m = read_glb(encode_glb(compile(kScene)));
  ASSERT_EQ(m.cameras.size(), 2u);
  const int v1 = node_named(m, "v1");
  ASSERT_GE(v1, 0);
  EXPECT_EQ(m.nodes[v1].camera, 0);
  EXPECT_EQ(m.nodes[v1].translation, (std::vector<double>{1, -3, 1.6}));
  EXPECT_TRUE(m.nodes[v1].extras.Get("start").Get<bool>());
  ASSERT_EQ(m.animations.size(), 1u);
  const tinygltf::Animation& a = m.animations[0];
  EXPECT_EQ(a.name, "p1");
  ASSERT_EQ(a.channels.size(), 2u);
  const tinygltf::Accessor& times = m.accessors[a.samplers[0].input];
  EXPECT_EQ(times.count, 3u);
  EXPECT_DOUBLE_EQ(times.maxValues[0], (4.0 + 4.0) / 2.0);  // 8 m at 2 m/s
  const tinygltf::Node& path = m.nodes[node_named(m, "p1")];
  EXPECT_NEAR(path.translation[2], 1.6, 1e-9);  // eye height over L0
  EXPECT_EQ(path.extras.Get("frames").GetNumberAsInt(), 121);
}

TEST(GltfWriter, CameraLooksWhereTheViewSays) {
  DiagnosticList d;
  auto scene = load_scene_from_string("navigate view v at=(0,0,1) yaw=90 pitch=-30\n", "t",
                                      LoadOptions{}, d);
  ASSERT_TRUE(scene);
  const auto keys = camera_keys(*scene, *scene->find("v"));
  ASSERT_EQ(keys.size(), 1u);
  const Eigen::Vector3d forward = keys[0].orientation * Eigen::Vector3d(0, 0, -1);
  EXPECT_TRUE(forward.isApprox(Eigen::Vector3d(0, std::cos(M_PI / 6), -0.5), 1e-9))
      << forward.transpose();
  const Eigen::Vector3d up = keys[0].orientation * Eigen::Vector3d::UnitY();
  EXPECT_GT(up.z(), 0.5);
}

TEST(GltfWriter, MergedLayoutKeepsElementsIdentifiable) {
  const GltfAsset asset = compile(kScene, GltfLayout::kMerged);
  const tinygltf::Model m = read_glb(encode_glb(asset));
  EXPECT_EQ(m.meshes.size(), 2u);  // one per level
  const tinygltf::Node& desk = m.nodes[node_named(m, "desk1")];
  EXPECT_EQ(desk.mesh, -1);
  const tinygltf::Value& ranges = desk.extras.Get("merged_ranges");
  ASSERT_TRUE(ranges.IsArray());
  ASSERT_EQ(ranges.ArrayLen(), 1u);
  const int mesh = ranges.Get(0).Get("mesh").GetNumberAsInt();
  const int primitive = ranges.Get(0).Get("primitive").GetNumberAsInt();
  const auto count = static_cast<std::size_t>(ranges.Get(0).Get("index_count").GetNumberAsInt());
  EXPECT_EQ(m.materials[m.meshes[mesh].primitives[primitive].material].name, "wood");
  EXPECT_GT(count, 0u);
  EXPECT_EQ(count % 3, 0u);
}

TEST(GltfWriter, AssimpReadsNodeNamesAndBoundingBoxes) {
  const std::string glb = encode_glb(compile(kScene));
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(glb.data(), glb.size(), 0, "glb");
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  const aiNode* box = scene->mRootNode->FindNode("b");
  ASSERT_NE(box, nullptr);
  ASSERT_EQ(box->mNumMeshes, 1u);
  // World bounding box of the box element: root (z up to y up) x level L1 x node x mesh.
  aiMatrix4x4 world;
  for (const aiNode* n = box; n != nullptr; n = n->mParent) world = n->mTransformation * world;
  const aiMesh* mesh = scene->mMeshes[box->mMeshes[0]];
  aiVector3D lo(1e9, 1e9, 1e9), hi(-1e9, -1e9, -1e9);
  for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
    const aiVector3D v = world * mesh->mVertices[i];
    lo.x = std::min(lo.x, v.x);
    lo.y = std::min(lo.y, v.y);
    lo.z = std::min(lo.z, v.z);
    hi.x = std::max(hi.x, v.x);
    hi.y = std::max(hi.y, v.y);
    hi.z = std::max(hi.z, v.z);
  }
  // In glTF's y-up frame: storey (x, y, z) is (x, z, -y). The box: x 0.5..1.5, y 0..2, z -1..-0.5.
  EXPECT_NEAR(lo.x, 0.5, 1e-4);
  EXPECT_NEAR(hi.x, 1.5, 1e-4);
  EXPECT_NEAR(lo.y, -1.0, 1e-4);
  EXPECT_NEAR(hi.y, -0.5, 1e-4);
  EXPECT_NEAR(lo.z, -2.0, 1e-4);
  EXPECT_NEAR(hi.z, 0.0, 1e-4);
  for (const char* id : {"w1", "d1", "desk0", "L0", "L1", "v1"})
    EXPECT_NE(scene->mRootNode->FindNode(id), nullptr) << id;
}

TEST(GltfWriter, GltfWithBinBesideIt) {
  const auto dir = testing::temp_dir("gltf_bin");
  DiagnosticList written;
  ASSERT_TRUE(write_gltf(compile(kScene), dir / "out.gltf", written)) << written.to_string();
  EXPECT_TRUE(std::filesystem::exists(dir / "out.bin"));
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &err, &warn, (dir / "out.gltf").string())) << err;
  EXPECT_EQ(model.buffers[0].uri, "out.bin");
  DiagnosticList obj;
  EXPECT_FALSE(write_gltf(compile(kScene), dir / "out.obj", obj));
  EXPECT_NE(obj.to_string().find("out.obj: error: the output must end in .glb or .gltf"),
            std::string::npos);
  EXPECT_FALSE(obj.has_io_errors());  // the input's mistake
  DiagnosticList missing;
  EXPECT_FALSE(write_gltf(compile(kScene), dir / "no" / "such" / "dir" / "out.glb", missing));
  EXPECT_TRUE(missing.has_io_errors());  // the system's
}

TEST(GltfWriter, GlbHeaderAndChunksAreAligned) {
  const std::string glb = encode_glb(compile(kScene));
  ASSERT_GE(glb.size(), 20u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  std::uint32_t length = 0, json_length = 0;
  std::memcpy(&length, glb.data() + 8, 4);
  std::memcpy(&json_length, glb.data() + 12, 4);
  EXPECT_EQ(length, glb.size());
  EXPECT_EQ(json_length % 4, 0u);
  EXPECT_EQ(glb.size() % 4, 0u);
}

TEST(GltfWriter, AWallFilledByItsDoorKeepsItsNode) {
  const tinygltf::Model m =
      read_glb(encode_glb(compile("add level L height=2\nadd wall w from=(0,0) to=(1,0)\nadd door "
                                  "d wall=w offset=0.5 width=1 height=2\n")));
  const int w = node_named(m, "w");
  ASSERT_GE(w, 0);
  EXPECT_EQ(m.nodes[w].mesh, -1);
  EXPECT_EQ(m.nodes[w].extras.Get("kind").Get<std::string>(), "wall");
}

TEST(GltfWriter, PathKeysTakeTheShortWayRound) {
  DiagnosticList d;
  auto scene = load_scene_from_string(
      "navigate path p points=[(0,0),(1,0),(1,1),(0,1),(0,0),(1,0)]\n", "t", LoadOptions{}, d);
  ASSERT_TRUE(scene) << d.to_string();
  const auto keys = camera_keys(*scene, *scene->find("p"));
  for (std::size_t i = 1; i < keys.size(); ++i)
    EXPECT_GE(keys[i].orientation.dot(keys[i - 1].orientation), 0.0);
}

}  // namespace
}  // namespace storey::script
