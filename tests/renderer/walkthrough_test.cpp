#include "storey/renderer/walkthrough.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>
#include "scratch_path.hpp"

namespace storey::renderer {
namespace {

namespace fs = std::filesystem;

// A red wall whose face is 3 m in front of the view v, looking +x, and a straight path 2 m
// long at 1 m/s and 5 frames per second: 11 frames.
const char* kScene =
    "add material red color=\"#ff0000\"\n"
    "add wall w from=(3.1, -6) to=(3.1, 6) thickness=0.2 height=3 material=red\n"
    "navigate view v at=(0, 0, 1.5) yaw=0 fov=60\n"
    "navigate path p speed=1 fps=5 points=[(0, -1), (0, 1)]\n";

// A fresh directory for one test, holding its scene script as wall.scene.
struct Fixture {
  fs::path dir, scene, out;

  explicit Fixture(const std::string& name, const std::string& script = kScene) {
    dir = storey::scratch_path("storey_walkthrough_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    scene = dir / "wall.scene";
    std::ofstream(scene) << script;
    out = dir / "frames";
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }

  WalkthroughRequest request() const {
    WalkthroughRequest r;
    r.input = scene;
    r.render.width = 64;
    r.render.height = 48;
    r.render.msaa = 1;
    r.output.directory = out;
    r.output.threads = 1;
    return r;
  }
};

std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

std::string frame(std::size_t index, const char* extension = ".png") {
  return FrameWriter::file_name("frame", index, extension);
}

TEST(Walkthrough, AViewRendersOneFrameAsAColourImage) {
  const Fixture f("view");
  WalkthroughRequest r = f.request();
  r.view = "v";
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_FALSE(d.has_errors());
  EXPECT_EQ(report.frames, 1u);
  EXPECT_EQ(report.total_frames, 1u);
  EXPECT_EQ(report.device.rfind("EGL ", 0), 0u) << report.device;
  EXPECT_GE(report.seconds, 0.0);
  EXPECT_EQ(files_in(f.out), (std::set<std::string>{"frame_000000.png"}));
  const cv::Mat image = cv::imread((f.out / "frame_000000.png").string());
  ASSERT_EQ(image.cols, 64);
  ASSERT_EQ(image.rows, 48);
  // The red wall fills the middle of the image (BGR).
  const cv::Vec3b centre = image.at<cv::Vec3b>(24, 32);
  EXPECT_GT(centre[2], 100);
  EXPECT_LT(centre[1], 40);
  EXPECT_LT(centre[0], 40);
}

TEST(Walkthrough, DepthIsWrittenInMillimetresAndInMetres) {
  const Fixture f("depth");
  WalkthroughRequest r = f.request();
  r.view = "v";
  r.output.color = false;
  r.output.depth = true;
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(files_in(f.out), (std::set<std::string>{"depth_000000.png", "depth_000000.tiff"}));
  const cv::Mat mm = cv::imread((f.out / "depth_000000.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mm.type(), CV_16UC1);
  EXPECT_NEAR(mm.at<std::uint16_t>(24, 32), 3000, 1);
  EXPECT_EQ(mm.at<std::uint16_t>(0, 32), 0);  // above the wall: nothing
  const cv::Mat m = cv::imread((f.out / "depth_000000.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_32FC1);
  EXPECT_NEAR(m.at<float>(24, 32), 3.0f, 0.001f);
}

TEST(Walkthrough, LabelsAreWrittenWithTheirLegend) {
  const Fixture f("labels");
  WalkthroughRequest r = f.request();
  r.view = "v";
  r.output.labels = true;
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(files_in(f.out),
            (std::set<std::string>{"frame_000000.png", "labels_000000.png", "labels.json"}));
  std::ifstream in(f.out / "labels.json");
  const nlohmann::json legend = nlohmann::json::parse(in);
  const auto wall = label_color("wall");
  ASSERT_TRUE(legend.contains("wall")) << legend.dump();
  EXPECT_EQ(legend["wall"], (nlohmann::json{wall[0], wall[1], wall[2]}));
  const cv::Mat labels = cv::imread((f.out / "labels_000000.png").string());
  const cv::Vec3b centre = labels.at<cv::Vec3b>(24, 32);
  EXPECT_EQ(centre, cv::Vec3b(wall[2], wall[1], wall[0]));
  EXPECT_EQ(labels.at<cv::Vec3b>(0, 32), cv::Vec3b(0, 0, 0));
}

TEST(Walkthrough, APathGivesFramesAtItsOwnFpsOrTheOneAsked) {
  const Fixture f("path_fps");
  WalkthroughRequest r = f.request();
  r.path = "p";
  r.output.directory.clear();  // no files
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(report.total_frames, 11u);  // 2 s at 5 fps, both ends
  EXPECT_EQ(report.frames, 11u);
  r.fps = 2;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(report.total_frames, 5u);
  EXPECT_FALSE(fs::exists(f.out));
}

TEST(Walkthrough, FramesRendersOnlyThatRangeUnderTheWalkthroughsNumbers) {
  const Fixture f("frames");
  WalkthroughRequest r = f.request();
  r.path = "p";
  r.frames = std::pair<std::size_t, std::size_t>{3, 5};
  std::vector<double> progress;
  r.progress = [&](double done) { progress.push_back(done); };
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(report.frames, 3u);
  EXPECT_EQ(report.total_frames, 11u);
  EXPECT_EQ(files_in(f.out), (std::set<std::string>{frame(3), frame(4), frame(5)}));
  ASSERT_EQ(progress.size(), 3u);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_DOUBLE_EQ(progress.back(), 1.0);
}

TEST(Walkthrough, TheFramesOfARangeAreThoseOfTheWholeWalkthrough) {
  const Fixture f("range_same");
  WalkthroughRequest r = f.request();
  r.path = "p";
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  const cv::Mat whole = cv::imread((f.out / frame(7)).string());
  r.output.directory = f.dir / "part";
  r.frames = std::pair<std::size_t, std::size_t>{7, 7};
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(files_in(f.dir / "part"), (std::set<std::string>{frame(7)}));
  const cv::Mat part = cv::imread((f.dir / "part" / frame(7)).string());
  ASSERT_FALSE(whole.empty());
  ASSERT_EQ(part.size(), whole.size());
  EXPECT_EQ(cv::norm(part, whole, cv::NORM_INF), 0.0);
}

TEST(Walkthrough, ATrajectoryGivesFramesAtTheFpsAsked) {
  const Fixture f("trajectory");
  std::ofstream(f.dir / "robot.traj") << "0 0 0 1.5 0 0 0\n1 0.5 0 1.5 0 0 0\n";
  WalkthroughRequest r = f.request();
  r.trajectory = f.dir / "robot.traj";
  r.fps = 4;
  r.output.directory.clear();
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(report.total_frames, 5u);
  EXPECT_EQ(report.frames, 5u);
}

TEST(Walkthrough, NoCameraSourceRendersOneFrameOfTheDefaultCamera) {
  const Fixture f("default");
  WalkthroughRequest r = f.request();
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(report.total_frames, 1u);
  EXPECT_EQ(files_in(f.out), (std::set<std::string>{frame(0)}));
}

TEST(Walkthrough, SideBySidePutsTheRealImageLeftOfTheRendering) {
  const Fixture f("compare");
  cv::imwrite((f.dir / "real.png").string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(0, 255, 0)));
  std::ofstream(f.dir / "poses.txt") << "# image x y z yaw pitch roll\n"
                                        "real.png 0 0 1.5 0 0 0\n"
                                        "real.png 0 0.5 1.5 0 0 0\n";
  WalkthroughRequest r = f.request();
  r.compare = f.dir / "poses.txt";
  WalkthroughReport report;
  DiagnosticList d;
  ASSERT_TRUE(render_walkthrough(r, &report, d)) << d.to_string();
  EXPECT_EQ(report.total_frames, 2u);
  EXPECT_EQ(files_in(f.out), (std::set<std::string>{frame(0), frame(1)}));
  const cv::Mat image = cv::imread((f.out / frame(1)).string());
  ASSERT_EQ(image.cols, 128);
  ASSERT_EQ(image.rows, 48);
  EXPECT_EQ(image.at<cv::Vec3b>(24, 16), cv::Vec3b(0, 255, 0));
  EXPECT_GT(image.at<cv::Vec3b>(24, 96)[2], 100);  // the red wall on the right
}

// An error's message, and that nothing was written.
void expect_error(const WalkthroughRequest& r, const Fixture& f, const std::string& message) {
  WalkthroughReport report;
  DiagnosticList d;
  EXPECT_FALSE(render_walkthrough(r, &report, d));
  EXPECT_TRUE(d.has_errors());
  EXPECT_NE(d.to_string().find(message), std::string::npos) << d.to_string();
  EXPECT_FALSE(fs::exists(f.out)) << f.out;
  EXPECT_EQ(report.frames, 0u);
}

TEST(Walkthrough, AnUnknownViewIsAnErrorAndWritesNothing) {
  const Fixture f("unknown_view");
  WalkthroughRequest r = f.request();
  r.view = "nowhere";
  expect_error(r, f, "no view 'nowhere' (the cameras are: ");
}

TEST(Walkthrough, AnUnknownPathIsAnErrorAndWritesNothing) {
  const Fixture f("unknown_path");
  WalkthroughRequest r = f.request();
  r.path = "v";
  expect_error(r, f, "no path 'v' (the animations are: p)");
}

TEST(Walkthrough, FramesOutsideTheWalkthroughAreAnError) {
  const Fixture f("frames_outside");
  WalkthroughRequest r = f.request();
  r.path = "p";
  r.frames = std::pair<std::size_t, std::size_t>{5, 11};
  expect_error(r, f, "frames 5:11 are outside this walkthrough's 0:10");
  r.frames = std::pair<std::size_t, std::size_t>{4, 3};
  expect_error(r, f, "frames 4:3 are outside this walkthrough's 0:10");
}

TEST(Walkthrough, TwoCameraSourcesAreAnError) {
  const Fixture f("two_sources");
  WalkthroughRequest r = f.request();
  r.view = "v";
  r.path = "p";
  expect_error(r, f, "give at most one of a view, a path, a trajectory and a comparison list");
}

TEST(Walkthrough, AScriptWithAnErrorIsAnErrorAtItsFile) {
  const Fixture f("bad_script", "add wall w from=(0, 0)\nnavigate view v at=(0, 0, 1.5)\n");
  WalkthroughRequest r = f.request();
  r.view = "v";
  expect_error(r, f, f.scene.string() + ":1:");
}

TEST(Walkthrough, AMissingInputIsAnError) {
  const Fixture f("missing_input");
  WalkthroughRequest r = f.request();
  r.input = f.dir / "nothing.scene";
  expect_error(r, f, (f.dir / "nothing.scene").string());
}

TEST(Walkthrough, AComparisonListNamingAMissingImageIsAnError) {
  const Fixture f("compare_missing");
  std::ofstream(f.dir / "poses.txt") << "gone.png 0 0 1.5 0 0 0\n";
  WalkthroughRequest r = f.request();
  r.compare = f.dir / "poses.txt";
  expect_error(r, f, "image '" + (f.dir / "gone.png").string() + "' does not exist");
}

}  // namespace
}  // namespace storey::renderer
