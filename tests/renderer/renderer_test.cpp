#include "storey/renderer/renderer.hpp"

#include <gtest/gtest.h>

#include "renderer_test_util.hpp"

namespace storey::renderer {
namespace {

// A red unlit-looking wall whose face is 3 m in front of a camera at the origin, looking +x.
const char* kWallScene =
    "add material red color=\"#ff0000\"\n"
    "add wall w from=(3.1, -6) to=(3.1, 6) thickness=0.2 height=3 material=red\n"
    "navigate view v at=(0, 0, 1.5) yaw=0 fov=60\n";

std::size_t at(const Frame& f, int x, int y) {
  return static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width) +
         static_cast<std::size_t>(x);
}

struct Rendered {
  std::optional<Model> model;
  std::unique_ptr<Renderer> renderer;
};

Rendered make(const std::string& script, const RenderOptions& options) {
  Rendered r;
  testing::context();
  r.model = testing::model_from_script(script);
  if (!r.model) return r;
  DiagnosticList d;
  r.renderer = Renderer::create(*r.model, options, {"test", 0, 0}, d);
  EXPECT_TRUE(r.renderer) << d.to_string();
  return r;
}

Camera view(const Model& m, const std::string& name) {
  DiagnosticList d;
  auto c = view_camera(m, name, d);
  EXPECT_TRUE(c) << d.to_string();
  return c ? *c : Camera{};
}

TEST(Renderer, DepthOfAWallAtThreeMetresIsRightToAMillimetre) {
  RenderOptions o;
  o.width = 160;
  o.height = 120;
  o.depth = true;
  o.labels = true;
  Rendered r = make(kWallScene, o);
  ASSERT_TRUE(r.renderer);
  const Frame f = r.renderer->render_one(view(*r.model, "v"));
  ASSERT_EQ(f.depth.size(), 160u * 120u);
  // The wall covers the middle rows: every pixel there is 3 m away along the optical axis.
  int checked = 0;
  for (int y = 30; y < 90; ++y)
    for (int x = 0; x < 160; ++x) {
      EXPECT_NEAR(f.depth[at(f, x, y)], 3.0f, 0.001f) << x << "," << y;
      ++checked;
    }
  EXPECT_EQ(checked, 60 * 160);
  // The wall is 3 m high and the camera at 1.5 m with a 60 deg field of view sees 1.73 m above
  // and below its axis at 3 m: the top and bottom rows look past the wall at nothing.
  EXPECT_EQ(f.depth[at(f, 80, 0)], 0.0f);
  EXPECT_EQ(f.depth[at(f, 80, 119)], 0.0f);
}

TEST(Renderer, LabelsAreTheKindColoursAndBlackForNothing) {
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.labels = true;
  Rendered r = make(kWallScene, o);
  ASSERT_TRUE(r.renderer);
  const Frame f = r.renderer->render_one(view(*r.model, "v"));
  const auto wall = label_color("wall");
  const std::size_t centre = at(f, 32, 24) * 4;
  EXPECT_EQ(f.labels[centre], wall[0]);
  EXPECT_EQ(f.labels[centre + 1], wall[1]);
  EXPECT_EQ(f.labels[centre + 2], wall[2]);
  const std::size_t top = at(f, 32, 0) * 4;
  EXPECT_EQ(f.labels[top] + f.labels[top + 1] + f.labels[top + 2], 0);
  EXPECT_NE(label_color("wall"), label_color("door"));
  EXPECT_NE(label_color("something new"), (Eigen::Matrix<std::uint8_t, 3, 1>(0, 0, 0)));
}

TEST(Renderer, LabelsOfTheMergedLayoutComeFromTheElementRanges) {
  testing::context();
  const std::string script =
      std::string(kWallScene) + "add floor f points=[(0, -6), (3, -6), (3, 6), (0, 6)]\n";
  for (auto layout : {script::GltfLayout::kElements, script::GltfLayout::kMerged}) {
    auto m = testing::model_from_script(script, layout);
    ASSERT_TRUE(m);
    RenderOptions o;
    o.width = 64;
    o.height = 48;
    o.labels = true;
    DiagnosticList d;
    auto r = Renderer::create(*m, o, {"test", 0, 0}, d);
    ASSERT_TRUE(r) << d.to_string();
    const Frame f = r->render_one(view(*m, "v"));
    auto colour = [&](int x, int y) {
      const std::size_t i = at(f, x, y) * 4;
      return Eigen::Matrix<std::uint8_t, 3, 1>(f.labels[i], f.labels[i + 1], f.labels[i + 2]);
    };
    EXPECT_EQ(colour(32, 20), label_color("wall"));
    EXPECT_EQ(colour(32, 46), label_color("floor"));
  }
}

TEST(Renderer, UnlitColourIsTheBaseColourAndTheBackgroundIsAsGiven) {
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  o.msaa = 1;
  o.shading = Shading::kUnlit;
  o.background = {0.2f, 0.4f, 0.6f};
  Rendered r = make(kWallScene, o);
  ASSERT_TRUE(r.renderer);
  const Frame f = r.renderer->render_one(view(*r.model, "v"));
  const std::size_t centre = at(f, 32, 24) * 4;
  EXPECT_EQ(f.color[centre], 255);
  EXPECT_EQ(f.color[centre + 1], 0);
  EXPECT_EQ(f.color[centre + 2], 0);
  const std::size_t top = at(f, 32, 0) * 4;
  EXPECT_EQ(f.color[top], 51);
  EXPECT_EQ(f.color[top + 1], 102);
  EXPECT_EQ(f.color[top + 2], 153);
}

TEST(Renderer, LitShadingDependsOnTheSunAndShadowsDarkenTheGround) {
  const std::string script =
      "add floor f points=[(-10, -10), (10, -10), (10, 10), (-10, 10)]\n"
      "add box b at=(0, 0) size=(2, 2, 4)\n"
      "navigate view top at=(0, 0, 30) look_at=(0, 0.01, 0) fov=40\n";
  RenderOptions o;
  o.width = 96;
  o.height = 96;
  Rendered plain = make(script, o);
  o.shadows = true;
  Rendered shadowed = make(script, o);
  ASSERT_TRUE(plain.renderer && shadowed.renderer);
  const Frame a = plain.renderer->render_one(view(*plain.model, "top"));
  const Frame b = shadowed.renderer->render_one(view(*shadowed.model, "top"));
  // The sun is in the south-east, 55 deg up: the shadow falls north-west of the box.
  // Look at the floor just north-west of the box (x < 0, y > 0 in the world; up-left in the
  // image of a camera looking down with north up).
  auto luma = [](const Frame& f, int x, int y) {
    const std::size_t i = at(f, x, y) * 4;
    return 0.3 * f.color[i] + 0.59 * f.color[i + 1] + 0.11 * f.color[i + 2];
  };
  double darker = 0;
  for (int y = 30; y < 44; ++y)
    for (int x = 30; x < 44; ++x) darker += luma(a, x, y) - luma(b, x, y);
  EXPECT_GT(darker / 196.0, 20.0);
  // Far from the box, shadows change nothing.
  EXPECT_NEAR(luma(a, 5, 90), luma(b, 5, 90), 1.0);
}

TEST(Renderer, PipelinedFramesComeInOrderAndMatchSingleFrames) {
  RenderOptions o;
  o.width = 80;
  o.height = 60;
  o.depth = true;
  o.frames_in_flight = 3;
  Rendered r = make(
      std::string(kWallScene) + "navigate path p speed=1 fps=5 points=[(0, -1), (0, 1), (1, 1)]\n",
      o);
  ASSERT_TRUE(r.renderer);
  DiagnosticList d;
  auto w = path_walkthrough(*r.model, "p", 0, PathInterpolation::kSmooth, d);
  ASSERT_TRUE(w) << d.to_string();
  std::vector<Frame> frames;
  r.renderer->render(w->frames, 100, [&](Frame&& f) { frames.push_back(std::move(f)); });
  ASSERT_EQ(frames.size(), w->frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].index, 100 + i);
  for (std::size_t i : {std::size_t{0}, frames.size() / 2, frames.size() - 1}) {
    const Frame single = r.renderer->render_one(w->frames[i]);
    EXPECT_EQ(single.color, frames[i].color) << i;
    EXPECT_EQ(single.depth, frames[i].depth) << i;
  }
}

TEST(Renderer, RejectsImpossibleSizes) {
  testing::context();
  auto m = testing::model_from_script(kWallScene);
  ASSERT_TRUE(m);
  RenderOptions o;
  o.width = 0;
  DiagnosticList d;
  EXPECT_FALSE(Renderer::create(*m, o, {"model.glb", 0, 0}, d));
  EXPECT_NE(d.to_string().find("model.glb: error: image size 0x"), std::string::npos)
      << d.to_string();
}

}  // namespace
}  // namespace storey::renderer
