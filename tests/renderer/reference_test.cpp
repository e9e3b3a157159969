// storey's unlit rendering against three.js's (tools/preview/reference.mjs) from the same
// cameras: the references were made by a different renderer, so a match means the glTF is
// read and drawn as glTF says, not merely that storey agrees with itself.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "renderer_test_util.hpp"
#include "storey/renderer/walkthrough.hpp"

namespace storey::renderer {
namespace {

namespace fs = std::filesystem;

TEST(ReferenceImages, UnlitRenderingMatchesThreeJsToThirtyDecibels) {
  const fs::path dir = fs::path(STOREY_SOURCE_DIR) / "tests/renderer/references";
  std::ifstream in(dir / "cases.json");
  ASSERT_TRUE(in) << "missing " << (dir / "cases.json");
  const nlohmann::json spec = nlohmann::json::parse(in);
  const int width = spec["size"][0], height = spec["size"][1];
  testing::context();
  int compared = 0;
  for (const auto& c : spec["cases"]) {
    const std::string name = c["name"], input_text = c["input"];
    SCOPED_TRACE(name);
    const fs::path input = input_text.rfind("shared:", 0) == 0
                               ? fs::path(testing::shared_data(input_text.substr(7)))
                               : fs::path(STOREY_SOURCE_DIR) / input_text;
    if (!fs::exists(input)) {
      std::cout << "skipping " << name << ": " << input << " is missing\n";
      continue;
    }
    DiagnosticList d;
    std::optional<Model> model = load_input(input, d);
    ASSERT_TRUE(model) << d.to_string();
    Camera camera = fit_camera(*model);
    if (c.contains("view")) {
      auto v = view_camera(*model, c["view"], d);
      ASSERT_TRUE(v) << d.to_string();
      camera = *v;
    }
    RenderOptions o;
    o.width = width;
    o.height = height;
    o.msaa = 1;
    o.shading = Shading::kUnlit;
    o.background =
        Eigen::Vector3f(spec["background"][0].get<float>(), spec["background"][1].get<float>(),
                        spec["background"][2].get<float>());
    DiagnosticList made;
    auto renderer = Renderer::create(*model, o, {name, 0, 0}, made);
    ASSERT_TRUE(renderer) << made.to_string();
    const Frame f = renderer->render_one(camera);
    cv::Mat reference = cv::imread((dir / (name + ".png")).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(reference.empty()) << "missing reference " << name << ".png";
    ASSERT_EQ(reference.cols, width);
    ASSERT_EQ(reference.rows, height);
    cv::cvtColor(reference, reference, cv::COLOR_BGR2RGB);
    std::vector<std::uint8_t> ref(reference.data, reference.data + reference.total() * 3);
    const double db = testing::psnr(f.color, 4, ref, 3, static_cast<std::size_t>(width * height));
    std::cout << name << ": PSNR " << db << " dB\n";
    EXPECT_GE(db, 30.0);
    if (db < 30.0) {
      // Leave ours beside the reference for a look.
      cv::Mat ours(height, width, CV_8UC4, const_cast<std::uint8_t*>(f.color.data()));
      cv::Mat bgr;
      cv::cvtColor(ours, bgr, cv::COLOR_RGBA2BGR);
      cv::imwrite((fs::temp_directory_path() / ("storey_" + name + ".png")).string(), bgr);
    }
    ++compared;
  }
  EXPECT_GE(compared, 4);  // the examples at least
}

}  // namespace
}  // namespace storey::renderer
