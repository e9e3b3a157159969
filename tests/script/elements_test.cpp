// The element library: meshes with outward normals, UVs, openings, stairs, furniture, models.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <numbers>
#include <string>
#include <tuple>

#include "build.hpp"
#include "test_util.hpp"

namespace storey::script::detail {
namespace {

struct Built {
  std::optional<Scene> scene;
  BuiltScene built;
  bool ok = false;
  std::string errors;
};

Built build(const std::string& source) {
  Built b;
  DiagnosticList d;
  b.scene = load_scene_from_string(source, "t.scene", LoadOptions{}, d);
  if (b.scene) b.ok = build_scene(*b.scene, &b.built, d);
  b.errors = d.to_string();
  return b;
}

const ElementGeometry& geometry(const Built& b, const std::string& id) {
  for (const ElementGeometry& g : b.built.geometries) {
    if (g.element->id() == id) return g;
  }
  ADD_FAILURE() << "no geometry for " << id;
  return b.built.geometries.front();
}

Eigen::AlignedBox3d bounds(const ElementGeometry& g) {
  Eigen::AlignedBox3d box;
  for (const Primitive& p : g.primitives()) {
    for (std::size_t i = 0; i < p.vertex_count(); ++i) {
      box.extend(
          Eigen::Vector3d(p.positions[3 * i], p.positions[3 * i + 1], p.positions[3 * i + 2]));
    }
  }
  return box;
}

double area(const ElementGeometry& g) {
  double a = 0;
  for (const Primitive& p : g.primitives()) {
    for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3) {
      auto v = [&](std::uint32_t i) {
        return Eigen::Vector3d(p.positions[3 * i], p.positions[3 * i + 1], p.positions[3 * i + 2]);
      };
      a += 0.5 * (v(p.indices[t + 1]) - v(p.indices[t]))
                     .cross(v(p.indices[t + 2]) - v(p.indices[t]))
                     .norm();
    }
  }
  return a;
}

// Every triangle's winding agrees with its vertex normals (counter-clockwise seen from outside),
// and for a closed convex solid the normals point away from its centre.
void expect_consistent(const ElementGeometry& g, bool convex) {
  const Eigen::Vector3d centre = bounds(g).center();
  for (const Primitive& p : g.primitives()) {
    ASSERT_EQ(p.normals.size(), p.positions.size());
    ASSERT_EQ(p.uvs.size() / 2, p.vertex_count());
    for (std::size_t t = 0; t + 2 < p.indices.size(); t += 3) {
      auto v = [&](std::uint32_t i) {
        return Eigen::Vector3d(p.positions[3 * i], p.positions[3 * i + 1], p.positions[3 * i + 2]);
      };
      const std::uint32_t a = p.indices[t], b = p.indices[t + 1], c = p.indices[t + 2];
      const Eigen::Vector3d face = (v(b) - v(a)).cross(v(c) - v(a));
      const Eigen::Vector3d n(p.normals[3 * a], p.normals[3 * a + 1], p.normals[3 * a + 2]);
      EXPECT_NEAR(n.norm(), 1.0, 1e-5);
      EXPECT_GT(face.dot(n), 0.0) << g.element->id() << " triangle " << t / 3;
      if (convex) {
        EXPECT_GT((v(a) + v(b) + v(c) - 3 * centre).dot(n), -1e-6) << g.element->id();
      }
    }
  }
}

TEST(Elements, BoxIsAClosedSolidWithOutwardNormals) {
  Built b = build("add box b at=(1,2) size=(2,1,0.5) base=0.25 yaw=30\n");
  ASSERT_TRUE(b.ok) << b.errors;
  const ElementGeometry& g = geometry(b, "b");
  EXPECT_EQ(g.primitives()[0].indices.size(), 36u);
  EXPECT_TRUE(bounds(g).min().isApprox(Eigen::Vector3d(-1, -0.5, 0), 1e-6));
  EXPECT_TRUE(g.translation.isApprox(Eigen::Vector3d(1, 2, 0.25), 1e-6));
  EXPECT_NEAR(area(g), 2 * (2 * 1 + 2 * 0.5 + 1 * 0.5), 1e-6);
  expect_consistent(g, true);
}

TEST(Elements, WallRunsFromItsStartAlongItsDirection) {
  Built b = build("add level L height=2.5\nadd wall w from=(1,1) to=(1,5) thickness=0.2\n");
  ASSERT_TRUE(b.ok) << b.errors;
  const ElementGeometry& g = geometry(b, "w");
  const Eigen::AlignedBox3d box = bounds(g);
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(0, -0.1, 0), 1e-6));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(4, 0.1, 2.5), 1e-6));
  const Eigen::Vector3d x = g.rotation * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(x.isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  expect_consistent(g, true);
}

TEST(Elements, DoorAndWindowCutTheirOpenings) {
  const std::string room = "add level L height=3\nadd wall w from=(0,0) to=(4,0) thickness=0.2\n";
  Built solid = build(room);
  Built cut = build(room +
                    "add door d wall=w offset=1 width=1 height=2\nadd window win wall=w offset=3 "
                    "width=1 height=1 sill=1\n");
  ASSERT_TRUE(solid.ok && cut.ok) << cut.errors;
  // Two faces of each opening disappear; its reveals (sides, lintel, sill) appear.
  const double expected = area(geometry(solid, "w")) - 2 * (1 * 2) - 2 * (1 * 1) +
                          0.2 * (2 + 2 + 1) + 0.2 * (1 + 1 + 1 + 1) -
                          0.2 * 1 /* door has no floor face */;
  EXPECT_NEAR(area(geometry(cut, "w")), expected, 1e-6);
  expect_consistent(geometry(cut, "w"), false);
  const ElementGeometry& door = geometry(cut, "d");
  EXPECT_NEAR(bounds(door).max().z(), 2.0, 0.01);
  EXPECT_NEAR(bounds(door).max().x(), 1.0, 0.01);  // the leaf spans the opening from its hinge
}

TEST(Elements, OpenDoorTurnsAboutItsHinge) {
  Built b = build(
      "add level L height=3\nadd wall w from=(0,0) to=(4,0)\nadd door d wall=w offset=1 width=1 "
      "open=90\n");
  ASSERT_TRUE(b.ok) << b.errors;
  const ElementGeometry& door = geometry(b, "d");
  EXPECT_TRUE(door.translation.isApprox(Eigen::Vector3d(0.5, 0, 0), 1e-6));
  // Opened 90 degrees to the wall's left: the leaf now points along +y.
  EXPECT_TRUE((door.rotation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-6));
  Built end = build(
      "add level L height=3\nadd wall w from=(0,0) to=(4,0)\nadd door d wall=w offset=1 width=1 "
      "hinge=end open=90\n");
  ASSERT_TRUE(end.ok) << end.errors;
  EXPECT_TRUE(geometry(end, "d").translation.isApprox(Eigen::Vector3d(1.5, 0, 0), 1e-6));
  EXPECT_TRUE((geometry(end, "d").rotation * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY(), 1e-6));
}

TEST(Elements, StairsClimbToTheirLevel) {
  Built up = build(
      "add level A z=0\nadd level B z=1.05\nadd stairs s to=B at=(0,0) tread=0.3 width=1.2\n");
  ASSERT_TRUE(up.ok) << up.errors;
  const ElementGeometry& g = geometry(up, "s");
  EXPECT_EQ(g.primitives()[0].indices.size(), 6u * 36u);
  EXPECT_NEAR(bounds(g).max().z(), 1.05, 1e-6);
  EXPECT_NEAR(bounds(g).max().x(), 1.8, 1e-6);
  Built down = build("add level A z=0\nadd level B z=-1\nadd stairs s to=B at=(0,0)\n");
  ASSERT_TRUE(down.ok) << down.errors;
  EXPECT_NEAR(bounds(geometry(down, "s")).min().z(), -1.0, 1e-6);
  EXPECT_NEAR(bounds(geometry(down, "s")).max().z(), -1.0 / 6, 1e-6);  // first tread one riser down
}

// flight_footprint, the ground the classifier's labels and the evaluation take a flight to
// cover, is where its mesh stands: up, down and a ramp.
TEST(Elements, AFlightsFootprintIsWhereItsMeshStands) {
  Built b = build(
      "add level A z=0\nadd level B z=1.05\nadd level C z=-1\n"
      "add stairs up level=A to=B at=(1,2) tread=0.3 width=1.2\n"
      "add stairs down level=A to=C at=(0,0) tread=0.25\n"
      "add ramp r level=A to=B at=(0,0) length=6 width=1.4\nadd wall w from=(0,0) to=(1,0)\n");
  ASSERT_TRUE(b.ok) << b.errors;
  for (const char* id : {"up", "down", "r"}) {
    const std::optional<FlightFootprint> f = flight_footprint(*b.scene->find(id));
    ASSERT_TRUE(f) << id;
    const Eigen::AlignedBox3d box = bounds(geometry(b, id));
    EXPECT_NEAR(f->length, box.max().x() - box.min().x(), 1e-6) << id;
    EXPECT_NEAR(f->width, box.max().y() - box.min().y(), 1e-6) << id;
  }
  const std::optional<FlightFootprint> up = flight_footprint(*b.scene->find("up"));
  EXPECT_NEAR(up->x, 1.0, 1e-9);
  EXPECT_NEAR(up->y, 2.0, 1e-9);
  EXPECT_NEAR(up->length, 1.8, 1e-9);  // 6 treads, the top one at B's height
  EXPECT_GT(up->rise, 0.0);
  EXPECT_LT(flight_footprint(*b.scene->find("down"))->rise, 0.0);
  EXPECT_FALSE(flight_footprint(*b.scene->find("w")));
}

TEST(Elements, FloorWithAHoleHasTheRightArea) {
  Built b = build(
      "add floor f points=[(0,0),(4,0),(4,3),(0,3)] holes=[[(1,1),(2,1),(2,2),(1,2)]] "
      "thickness=0\n");
  ASSERT_TRUE(b.ok) << b.errors;
  EXPECT_NEAR(area(geometry(b, "f")), 12.0 - 1.0, 1e-6);
  Built slab =
      build("add floor f points=[(0,0),(0,3),(4,3),(4,0)] thickness=0.2\n");  // clockwise outline
  ASSERT_TRUE(slab.ok) << slab.errors;
  EXPECT_NEAR(area(geometry(slab, "f")), 2 * 12.0 + 0.2 * 14, 1e-6);
  expect_consistent(geometry(slab, "f"), true);
  EXPECT_NEAR(bounds(geometry(slab, "f")).max().z(), 0.0, 1e-6);
}

TEST(Elements, AJaggedOutlineOverTheTessellatorsBudgetIsAnErrorNotAHang) {
  // A star of 10,000 points whose radius jumps at every point: a line across it meets over a
  // thousand edges, and the tessellator took 21 s (25,000 points: over 5 minutes).
  std::string star = "add floor f points=[";
  for (int i = 0; i < 10000; ++i) {
    const double a = 2 * std::numbers::pi * i / 10000, r = i % 2 == 0 ? 10.0 : 5.0;
    star += fmt::format("{}({:.5f}, {:.5f})", i == 0 ? "" : ", ", r * std::cos(a), r * std::sin(a));
  }
  Built b = build(star + "]\n");
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.errors.find("floor 'f': its outline is too jagged to triangulate: 10000 points"),
            std::string::npos)
      << b.errors.substr(0, 300);
  // A smooth outline of as many points is far under the budget.
  std::string circle = "add floor g points=[";
  for (int i = 0; i < 10000; ++i) {
    const double a = 2 * std::numbers::pi * i / 10000;
    circle +=
        fmt::format("{}({:.5f}, {:.5f})", i == 0 ? "" : ", ", 10 * std::cos(a), 10 * std::sin(a));
  }
  EXPECT_TRUE(build(circle + "]\n").ok);
}

TEST(Elements, LShapedFloorTriangulates) {
  Built b = build("add floor f points=[(0,0),(4,0),(4,1),(1,1),(1,3),(0,3)] thickness=0\n");
  ASSERT_TRUE(b.ok) << b.errors;
  EXPECT_NEAR(area(geometry(b, "f")), 4 + 2, 1e-6);
  expect_consistent(geometry(b, "f"), false);
}

TEST(Elements, CeilingFacesDown) {
  Built b = build("add level L height=2.5\nadd ceiling c points=[(0,0),(1,0),(1,1)] thickness=0\n");
  ASSERT_TRUE(b.ok) << b.errors;
  const Primitive& p = geometry(b, "c").primitives()[0];
  EXPECT_NEAR(p.normals[2], -1.0, 1e-6);
  EXPECT_NEAR(p.positions[2], 2.5, 1e-6);
}

TEST(Elements, RampAndStepAndColumn) {
  Built b = build(
      "add level A z=0\nadd level B z=0.5\nadd ramp r to=B at=(0,0) length=6 width=1\n"
      "add step s rise=-0.05 at=(0,0) depth=0.2\nadd column c at=(0,0) radius=0.25 height=2\n");
  ASSERT_TRUE(b.ok) << b.errors;
  EXPECT_TRUE(bounds(geometry(b, "r")).max().isApprox(Eigen::Vector3d(6, 0.5, 0.5), 1e-6));
  expect_consistent(geometry(b, "r"), true);
  EXPECT_NEAR(bounds(geometry(b, "s")).min().z(), -0.05, 1e-6);
  EXPECT_NEAR(bounds(geometry(b, "s")).min().x(), -0.2, 1e-6);
  EXPECT_NEAR(bounds(geometry(b, "c")).max().x(), 0.25, 1e-6);
  EXPECT_NEAR(bounds(geometry(b, "c")).max().z(), 2.0, 1e-6);
  expect_consistent(geometry(b, "c"), true);
}

TEST(Elements, FurnitureHasItsSizes) {
  for (const char* kind : {"desk", "table", "chair", "cabinet", "shelf"}) {
    Built b = build(std::string("add ") + kind + " f at=(0,0) width=1 depth=0.5 height=0.8\n");
    ASSERT_TRUE(b.ok) << b.errors;
    const Eigen::AlignedBox3d box = bounds(geometry(b, "f"));
    EXPECT_NEAR(box.max().z(), 0.8, 1e-6) << kind;
    EXPECT_NEAR(box.min().z(), 0.0, 1e-6) << kind;
    EXPECT_NEAR(box.sizes().x(), 1.0, 0.05) << kind;
    EXPECT_LE(box.sizes().y(), 0.56) << kind;  // handles stand a little proud of a cabinet
  }
}

TEST(Elements, ModelIsImportedThroughAssimp) {
  const auto dir = storey::script::testing::temp_dir("model");
  storey::script::testing::write(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n");
  storey::script::testing::write(dir / "a.scene",
                                 "add model m file=\"tri.obj\" at=(5,5) scale=2\n");
  DiagnosticList d;
  auto scene = load_scene(dir / "a.scene", LoadOptions{}, d);
  ASSERT_TRUE(scene) << d.to_string();
  BuiltScene built;
  ASSERT_TRUE(build_scene(*scene, &built, d)) << d.to_string();
  ASSERT_EQ(built.geometries.size(), 1u);
  // y up in the file becomes z up: the triangle stands 2 m tall (before the node's scale of 2).
  EXPECT_NEAR(bounds(built.geometries[0]).max().z(), 2.0, 1e-6);
  EXPECT_TRUE(built.geometries[0].scale.isApprox(Eigen::Vector3d(2, 2, 2), 1e-6));
}

TEST(Elements, ModelWithoutAScaleHasTheDocumentedScaleOfOne) {
  const auto dir = storey::script::testing::temp_dir("model-unscaled");
  storey::script::testing::write(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n");
  storey::script::testing::write(dir / "a.scene", "add model m file=\"tri.obj\" at=(0,0)\n");
  DiagnosticList d;
  auto scene = load_scene(dir / "a.scene", LoadOptions{}, d);
  ASSERT_TRUE(scene) << d.to_string();
  BuiltScene built;
  ASSERT_TRUE(build_scene(*scene, &built, d)) << d.to_string();
  ASSERT_EQ(built.geometries.size(), 1u);
  EXPECT_TRUE(built.geometries[0].scale.isApprox(Eigen::Vector3d(1, 1, 1), 1e-12));
}

TEST(Elements, AModelThatIsAFifoIsAnErrorNotAHang) {
  const auto dir = storey::script::testing::temp_dir("model-fifo");
  ASSERT_EQ(::mkfifo((dir / "pipe.obj").c_str(), 0600), 0);
  storey::script::testing::write(dir / "a.scene", "add model m file=\"pipe.obj\" at=(0,0)\n");
  DiagnosticList d;
  auto scene = load_scene(dir / "a.scene", LoadOptions{}, d);
  BuiltScene built;
  if (scene) {
    EXPECT_FALSE(build_scene(*scene, &built, d));  // the builder reads models
  }
  EXPECT_NE(d.to_string().find("is not a regular file"), std::string::npos) << d.to_string();
}

TEST(Elements, UnreadableModelIsAnErrorAtItsFileParameter) {
  Built b = build("add model m file=\"missing.obj\" at=(0,0)\n");
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.errors.find("t.scene:1:18: error: model 'm': cannot read"), std::string::npos)
      << b.errors;
}

TEST(Elements, TextureFileMustBeAnImage) {
  const auto dir = storey::script::testing::temp_dir("texture");
  storey::script::testing::write(dir / "fake.png", "not an image");
  storey::script::testing::write(
      dir / "a.scene", "add material m texture=\"fake.png\"\nadd box b at=(0,0) material=m\n");
  DiagnosticList d;
  auto scene = load_scene(dir / "a.scene", LoadOptions{}, d);
  ASSERT_TRUE(scene) << d.to_string();
  BuiltScene built;
  EXPECT_FALSE(build_scene(*scene, &built, d));
  EXPECT_NE(d.to_string().find("texture '" + (dir / "fake.png").string() +
                               "' is not a PNG or JPEG image"),
            std::string::npos)
      << d.to_string();
}

// A texture whose header claims more pixels than storey render reads one image with is an error
// at its parameter, read from the header (the JPEG passed stb and reached OpenCV's assertion
// when rendered; the PNG was "not a PNG or JPEG image").
TEST(Elements, TextureHeaderPastThePixelLimitIsAnError) {
  const auto dir = storey::script::testing::temp_dir("texture_size");
  const std::string png_ihdr =
      std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\x02\0\0\0", 29);
  static const char kJpegSof[] =
      "\xff\xd8\xff\xc0\0\x11\x08\xff\xff\xff\xff\x03\x01\x11\0\x02\x11\0\x03\x11\0\xff\xd9";
  const std::string jpeg_sof(kJpegSof, sizeof kJpegSof - 1);  // not past the literal's end
  for (const auto& [file, bytes, size] :
       {std::tuple<std::string, std::string, std::string>{"big.png", png_ihdr, "100000 x 100000"},
        {"big.jpg", jpeg_sof, "65535 x 65535"}}) {
    storey::script::testing::write(dir / file, bytes);
    storey::script::testing::write(dir / "a.scene", "add material m texture=\"" + file +
                                                        "\"\nadd box b at=(0,0) material=m\n");
    DiagnosticList d;
    auto scene = load_scene(dir / "a.scene", LoadOptions{}, d);
    ASSERT_TRUE(scene) << d.to_string();
    BuiltScene built;
    EXPECT_FALSE(build_scene(*scene, &built, d));
    EXPECT_NE(
        d.to_string().find("a.scene:1:24: error: material 'm': texture '" + (dir / file).string() +
                           "' is " + size + " pixels; at most 268435456 pixels are allowed"),
        std::string::npos)
        << d.to_string();
  }
}

}  // namespace
}  // namespace storey::script::detail
