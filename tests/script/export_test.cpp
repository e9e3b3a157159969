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
    DiagnosticList d;
    ASSERT_TRUE(export_mesh(glb, path, d)) << ext << ": " << d.to_string();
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
  DiagnosticList d;
  EXPECT_FALSE(export_mesh("", "x.fbx", d));
  EXPECT_NE(
      d.to_string().find("x.fbx: error: cannot export to '.fbx': use .obj, .dae, .stl or .ply"),
      std::string::npos);
  EXPECT_FALSE(d.has_io_errors());
}

}  // namespace
}  // namespace storey::script
