// Export through assimp to OBJ, Collada, STL and PLY.
#include "storey/script/export.hpp"

#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Importer.hpp>

#include "test_util.hpp"

namespace storey::script {
namespace {

TEST(Export, EveryFormatReadsBackWithTheSameTriangleCount) {
  const std::string glb =
      encode_glb(testing::compile("add box a at=(0,0)\nadd box b at=(3,0) size=(1,1,2)\n"));
  const auto dir = testing::temp_dir("export");
  for (const std::string& ext : export_extensions()) {
    const auto path = dir / ("out" + ext);
    std::string error;
    ASSERT_TRUE(export_mesh(glb, path, &error)) << ext << ": " << error;
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path.string(), 0);
    ASSERT_NE(scene, nullptr) << ext << ": " << importer.GetErrorString();
    unsigned faces = 0;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) faces += scene->mMeshes[i]->mNumFaces;
    EXPECT_EQ(faces, 24u) << ext;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "out.mtl"));
  std::string error;
  const std::string obj = *read_file(dir / "out.obj", &error);
  EXPECT_NE(obj.find("mtllib out.mtl"), std::string::npos);
}

TEST(Export, UnknownFormatIsAnError) {
  std::string error;
  EXPECT_FALSE(export_mesh("", "x.fbx", &error));
  EXPECT_NE(error.find("use .obj, .dae, .stl or .ply"), std::string::npos);
}

}  // namespace
}  // namespace storey::script
