// The `storey` command as a user runs it: exit statuses, error lines, no partial output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "../slam/slam_test_util.hpp"
#include "storey/core/file_io.hpp"

namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr together
};

CommandResult run_with_env(const std::string& env, const std::string& args) {
  CommandResult r;
  const std::string command = env + " " + std::string(STOREY_BINARY) + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

CommandResult run(const std::string& args) {
  return run_with_env("", args);
}

fs::path temp_dir(const std::string& name) {
  auto dir = fs::temp_directory_path() / ("storey_cli_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& path, const std::string& text) {
  std::string error;
  ASSERT_TRUE(storey::write_file_atomically(path, text, &error)) << error;
}

TEST(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").output, "storey " STOREY_VERSION "\n");
  for (const char* sub : {"compile", "check", "fmt", "export", "kinds", "render", "simulate", "map",
                          "extract", "eval"}) {
    const CommandResult r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << sub;
  }
}

TEST(Cli, CompilesAScriptIntoGlb) {
  const auto dir = temp_dir("compile");
  write(dir / "a.scene", "add box b at=(0,0)\n");
  const CommandResult r =
      run("compile " + (dir / "a.scene").string() + " -o " + (dir / "a.glb").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "a.glb"));
  const CommandResult d =
      run("compile " + (dir / "a.scene").string());  // default output beside the script
  EXPECT_EQ(d.status, 0) << d.output;
}

TEST(Cli, ErrorsAreFileLineColumnWithStatus2AndNoOutputFile) {
  const auto dir = temp_dir("errors");
  const std::string script = (dir / "bad.scene").string();
  write(dir / "bad.scene",
        "add wall w1 from=(0,0) to=(1,0) heigth=3\nadd door d wall=nope offset=1\nadd box b "
        "at=(0,0) yaw=2m\n");
  const CommandResult r = run("compile " + script + " -o " + (dir / "bad.glb").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(
      r.output.find(script +
                    ":1:33: error: unknown parameter 'heigth' for wall (did you mean 'height'?)"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(script + ":3:24: error: 'yaw' is an angle; 2m is a length"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(script + ":2:17: error: door 'd': no wall 'nope'"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.glb"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()),
            1);  // no temporary left
}

TEST(Cli, ExistingOutputSurvivesAFailedCompile) {
  const auto dir = temp_dir("keep");
  write(dir / "out.glb", "previous");
  write(dir / "bad.scene", "add box\n");
  EXPECT_EQ(
      run("compile " + (dir / "bad.scene").string() + " -o " + (dir / "out.glb").string()).status,
      2);
  std::string error;
  EXPECT_EQ(*storey::read_file(dir / "out.glb", &error), "previous");
}

TEST(Cli, MissingInputAndUnwritableOutput) {
  const CommandResult missing = run("compile /nonexistent/x.scene -o /tmp/x.glb");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("/nonexistent/x.scene: error: cannot open"), std::string::npos)
      << missing.output;
  const auto dir = temp_dir("unwritable");
  write(dir / "a.scene", "add box b at=(0,0)\n");
  const CommandResult out =
      run("compile " + (dir / "a.scene").string() + " -o /nonexistent/dir/a.glb");
  EXPECT_EQ(out.status, 2);
  EXPECT_NE(out.output.find("/nonexistent/dir/a.glb: error: cannot write"), std::string::npos)
      << out.output;
  const CommandResult ext =
      run("compile " + (dir / "a.scene").string() + " -o " + (dir / "a.fbx").string());
  EXPECT_EQ(ext.status, 2);
}

TEST(Cli, CheckWritesNothingAndReportsEverything) {
  const auto dir = temp_dir("check");
  write(dir / "a.scene", "add box b at=(0,0)\n");
  EXPECT_EQ(run("check " + (dir / "a.scene").string()).status, 0);
  write(dir / "b.scene", "add box b at=(0,0) size=(1,1)\nadd box b at=(1,1)\n");
  const CommandResult r = run("check " + (dir / "b.scene").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find(":1:"), std::string::npos);
  EXPECT_NE(r.output.find(":2:"), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
}

TEST(Cli, FmtPrintsChecksAndRewrites) {
  const auto dir = temp_dir("fmt");
  const std::string file = (dir / "a.scene").string();
  write(dir / "a.scene", "add  box b   at=(0,0)\n");
  EXPECT_EQ(run("fmt " + file).output, "add box b at=(0, 0)\n");
  EXPECT_EQ(run("fmt --check " + file).status, 1);
  EXPECT_EQ(run("fmt -i " + file).status, 0);
  EXPECT_EQ(run("fmt --check " + file).status, 0);
  write(dir / "bad.scene", "add (\n");
  EXPECT_EQ(run("fmt " + (dir / "bad.scene").string()).status, 2);
}

TEST(Cli, ExportsScriptsAndGlb) {
  const auto dir = temp_dir("export");
  write(dir / "a.scene", "add box b at=(0,0)\n");
  EXPECT_EQ(run("export " + (dir / "a.scene").string() + " -o " + (dir / "a.stl").string()).status,
            0);
  EXPECT_GT(fs::file_size(dir / "a.stl"), 84u);
  ASSERT_EQ(run("compile " + (dir / "a.scene").string() + " -o " + (dir / "a.glb").string()).status,
            0);
  EXPECT_EQ(run("export " + (dir / "a.glb").string() + " -o " + (dir / "a.obj").string()).status,
            0);
  EXPECT_TRUE(fs::exists(dir / "a.mtl"));
  const CommandResult bad =
      run("export " + (dir / "a.scene").string() + " -o " + (dir / "a.xyz").string());
  EXPECT_EQ(bad.status, 2);
}

TEST(Cli, KindsListsTheSchema) {
  const CommandResult r = run("kinds");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("60deg"), std::string::npos);  // a default angle prints as written
  for (const char* kind : {"wall", "door", "stairs", "model", "view", "path"}) {
    EXPECT_NE(r.output.find(std::string(kind) + " ("), std::string::npos) << kind;
  }
}

TEST(Cli, CompilesTheExamples) {
  const auto dir = temp_dir("examples");
  for (const char* name : {"tutorial", "test-site"}) {
    const std::string script =
        std::string(STOREY_SOURCE_DIR) + "/examples/" + name + "/" + name + ".scene";
    const CommandResult r =
        run("compile " + script + " -o " + (dir / (std::string(name) + ".glb")).string());
    EXPECT_EQ(r.status, 0) << name << ": " << r.output;
  }
}

TEST(Cli, OutputDoesNotDependOnTheWorkingDirectory) {
  const auto dir = temp_dir("cwd");
  const std::string tutorial = std::string(STOREY_SOURCE_DIR) + "/examples/tutorial";
  ASSERT_EQ(run("compile " + tutorial + "/tutorial.scene -o " + (dir / "a.glb").string()).status,
            0);
  const std::string command = "cd " + tutorial + " && " + STOREY_BINARY +
                              " compile tutorial.scene -o " + (dir / "b.glb").string();
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::string error;
  EXPECT_EQ(*storey::read_file(dir / "a.glb", &error), *storey::read_file(dir / "b.glb", &error));
}

TEST(Cli, ExportsAGltfWithItsTexturesAsFiles) {
  const auto dir = temp_dir("export_gltf");
  const std::string tutorial = std::string(STOREY_SOURCE_DIR) + "/examples/tutorial/tutorial.scene";
  ASSERT_EQ(run("compile " + tutorial + " -o " + (dir / "t.gltf").string()).status, 0);
  const CommandResult r =
      run("export " + (dir / "t.gltf").string() + " -o " + (dir / "t.obj").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::string error;
  const std::string mtl = *storey::read_file(dir / "t.mtl", &error);
  EXPECT_EQ(mtl.find("map_Kd *"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("map_Kd t_texture0.png"), std::string::npos) << mtl;
  EXPECT_TRUE(fs::exists(dir / "t_texture0.png"));
}

TEST(Cli, WrongCommandLineIsStatus2) {
  EXPECT_EQ(run("compile").status, 2);
  EXPECT_EQ(run("frobnicate x").status, 2);
  EXPECT_EQ(run("compile a.scene --layout sideways").status, 2);
  EXPECT_EQ(run("--help").status, 0);
}

TEST(Cli, PrintConfigReadsBackAndConfigErrorsHaveLines) {
  const auto dir = temp_dir("config");
  const CommandResult printed = run("compile --print-config --layout merged");
  ASSERT_EQ(printed.status, 0);
  EXPECT_NE(printed.output.find("layout: merged"), std::string::npos) << printed.output;
  write(dir / "printed.yaml", printed.output);
  EXPECT_EQ(run("compile --config " + (dir / "printed.yaml").string() + " --print-config").output,
            printed.output);

  write(dir / "small.yaml", "limits:\n  max_elements: 2\n");
  write(dir / "a.scene", "add box a at=(0,0)\nadd box b at=(1,0)\nadd box c at=(2,0)\n");
  const CommandResult limited =
      run("compile " + (dir / "a.scene").string() + " --config " + (dir / "small.yaml").string());
  EXPECT_EQ(limited.status, 2);
  EXPECT_NE(limited.output.find("more than 2 elements"), std::string::npos) << limited.output;

  write(dir / "bad.yaml", "layout: sideways\nlimits:\n  max_elemnts: 3\n");
  const CommandResult bad =
      run("compile " + (dir / "a.scene").string() + " --config " + (dir / "bad.yaml").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("bad.yaml:1:9: error: 'layout' is elements or merged"),
            std::string::npos)
      << bad.output;
  EXPECT_NE(bad.output.find(
                "bad.yaml:3:3: error: unknown limit 'max_elemnts' (did you mean 'max_elements'?)"),
            std::string::npos)
      << bad.output;
}

}  // namespace

namespace {

const char* kRenderScene =
    "add floor f points=[(0, 0), (6, 0), (6, 4), (0, 4)]\n"
    "add wall w from=(0, 4) to=(6, 4)\n"
    "navigate view v at=(3, 0.5, 1.6) look_at=(3, 4, 1)\n"
    "navigate path p speed=1 fps=4 points=[(1, 1), (5, 1)]\n";

std::size_t count_files(const fs::path& dir, const std::string& prefix) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
  return n;
}

TEST(CliRender, RendersAViewWithDepthAndLabels) {
  const auto dir = temp_dir("render_view");
  write(dir / "a.scene", kRenderScene);
  const CommandResult r =
      run("render " + (dir / "a.scene").string() + " --view v --size 64x48 --depth --labels -o " +
          (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rendered 1 of 1 frames at 64x48"), std::string::npos) << r.output;
  for (const char* f : {"frame_000000.png", "depth_000000.png", "depth_000000.tiff",
                        "labels_000000.png", "labels.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
}

TEST(CliRender, AFrameRangeRendersExactlyThoseFramesOfAPath) {
  const auto dir = temp_dir("render_range");
  write(dir / "a.scene", kRenderScene);
  // 4 m at 1 m/s and 4 fps: frames 0..16. Two machines could split them so.
  CommandResult r = run("render " + (dir / "a.scene").string() +
                        " --path p --size 32x24 --frames 3:7 -o " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rendered 5 of 17 frames"), std::string::npos) << r.output;
  EXPECT_EQ(count_files(dir / "out", "frame_"), 5u);
  EXPECT_TRUE(fs::exists(dir / "out" / "frame_000003.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "frame_000007.png"));
  r = run("render " + (dir / "a.scene").string() + " --path p --size 32x24 --frames 8:16 -o " +
          (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count_files(dir / "out", "frame_"), 14u);
  r = run("render " + (dir / "a.scene").string() + " --path p --size 32x24 --frames 10:17 -o " +
          (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("frames 10:17 are outside this walkthrough's 0:16"), std::string::npos)
      << r.output;
}

TEST(CliRender, WritesAVideoWithoutImages) {
  const auto dir = temp_dir("render_video");
  write(dir / "a.scene", kRenderScene);
  const CommandResult r = run("render " + (dir / "a.scene").string() +
                              " --path p --size 64x48 --video " + (dir / "walk.mp4").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(fs::file_size(dir / "walk.mp4"), 0u);
  EXPECT_EQ(count_files(dir, "."), 0u);  // no temporary file left
}

TEST(CliRender, BadInputIsOneErrorLineAndStatus2) {
  const auto dir = temp_dir("render_errors");
  write(dir / "a.scene", kRenderScene);
  write(dir / "corrupt.glb", "glTF garbage");
  write(dir / "blocker", "a file where a directory should be");
  struct Case {
    std::string args, expected;
  };
  const std::string scene = (dir / "a.scene").string();
  const std::vector<Case> cases = {
      {(dir / "missing.glb").string() + " -o " + (dir / "o").string(), "missing.glb: error:"},
      {(dir / "corrupt.glb").string() + " -o " + (dir / "o").string(),
       "corrupt.glb: error: not a readable glTF 2.0 GLB"},
      {scene + " --view nope -o " + (dir / "o").string(), "no view 'nope'"},
      {scene + " --size 12 -o " + (dir / "o").string(), "--size must be WxH"},
      {scene + " -o " + (dir / "blocker" / "x").string(), "cannot create the output directory"},
      {scene + " --video " + (dir / "nodir" / "v.mp4").string(), "v.mp4: error: cannot write"},
      {scene + " --video " + (dir / "v.avi").string(), "v.avi: error: the video must be an .mp4"},
      {scene + " --trajectory " + (dir / "none.txt").string() + " -o " + (dir / "o").string(),
       "none.txt"},
      {scene, "nothing to write"},
      {scene + " --egl x11 -o " + (dir / "o").string(), "--egl"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run("render " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.find("Segmentation"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(dir / "nodir"));
  // No EGL at all: GLVND finds no vendor library.
  const CommandResult no_egl = run_with_env("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json",
                                            "render " + scene + " -o " + (dir / "o").string());
  EXPECT_EQ(no_egl.status, 2) << no_egl.output;
  EXPECT_NE(no_egl.output.find("egl: error: "), std::string::npos) << no_egl.output;
}

TEST(CliRender, SideBySideWritesRealNextToRendered) {
  const auto dir = temp_dir("render_compare");
  write(dir / "a.scene", kRenderScene);
  // A "real" image: a rendering of the same view, then the comparison list naming it.
  CommandResult r = run("render " + (dir / "a.scene").string() + " --view v --size 40x30 -o " +
                        (dir / "real").string());
  ASSERT_EQ(r.status, 0) << r.output;
  write(dir / "poses.txt",
        "# image x y z yaw pitch roll\nreal/frame_000000.png 3 0.5 1.6 90 10 0\n"
        "real/frame_000000.png 3 0.5 1.6 90 -10 0\n");
  r = run("render " + (dir / "a.scene").string() + " --compare " + (dir / "poses.txt").string() +
          " --size 40x30 -o " + (dir / "side").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(count_files(dir / "side", "frame_"), 2u);
  write(dir / "bad.txt", "real/frame_000000.png 3 0.5\n");
  r = run("render " + (dir / "a.scene").string() + " --compare " + (dir / "bad.txt").string() +
          " -o " + (dir / "side").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad.txt:1:1: error: expected 'IMAGE x y z yaw pitch roll'"),
            std::string::npos)
      << r.output;
}

}  // namespace

namespace {

TEST(CliSimulate, WritesADatasetAndReportsBadInput) {
  const auto dir = temp_dir("simulate");
  write(dir / "w.scene",
        "add floor f points=[(-5, -5), (5, -5), (5, 5), (-5, 5)]\n"
        "navigate path p points=[(0, 0), (1, 0)]\n");
  CommandResult r = run("simulate " + (dir / "w.scene").string() + " --path p --seed 3 -o " +
                        (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("simulated"), std::string::npos) << r.output;
  for (const char* f :
       {"dataset.yaml", "laser.clf", "imu.csv", "calib.yaml", "settings.yaml", "stereo/frames.csv",
        "truth/poses.csv", "truth/world.glb", "truth/world.scene"})
    EXPECT_TRUE(fs::exists(dir / "run" / f)) << f;
  // Again over the same dataset: replaced.
  r = run("simulate " + (dir / "w.scene").string() + " --path p --no-stereo -o " +
          (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run" / "stereo"));
  fs::create_directories(dir / "other");
  write(dir / "other" / "keep.txt", "a user's file");
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {(dir / "missing.scene").string() + " --path p -o " + (dir / "x").string(),
       "missing.scene: error:"},
      {(dir / "w.scene").string() + " --path nope -o " + (dir / "x").string(),
       "no path 'nope' (the paths are: p)"},
      {(dir / "w.scene").string() + " --path p -o " + (dir / "other").string(),
       "exists and is not a storey dataset"},
      {(dir / "w.scene").string() + " --path p -o " + (dir / "no" / "such" / "run").string(),
       "its parent directory does not exist"},
      {(dir / "w.scene").string() + " -o " + (dir / "x").string(), "--path and -o are required"},
  };
  for (const Case& c : cases) {
    const CommandResult bad = run("simulate " + c.args);
    EXPECT_EQ(bad.status, 2) << c.args << "\n" << bad.output;
    EXPECT_NE(bad.output.find(c.expected), std::string::npos) << c.args << "\n" << bad.output;
  }
  EXPECT_TRUE(fs::exists(dir / "other" / "keep.txt"));
  EXPECT_FALSE(fs::exists(dir / "x"));
  // --print-config is read back by --config.
  r = run("simulate --print-config");
  ASSERT_EQ(r.status, 0);
  write(dir / "s.yaml", r.output);
  EXPECT_EQ(run("simulate --config " + (dir / "s.yaml").string() + " --print-config").output,
            r.output);
}

}  // namespace

namespace {

TEST(CliEval, SlamRelationsOfATrajectory) {
  const auto dir = temp_dir("eval");
  write(dir / "t.txt", "# t x y theta\n10 0 0 0\n11 1 0 0\n12 2 0 0\n");
  write(dir / "r.relations", "10 11 1 0 0 0 0 0\n11 12 1.2 0 0 0 0 0\n");
  CommandResult r = run("eval slam --relations " + (dir / "r.relations").string() +
                        " --trajectory " + (dir / "t.txt").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("relations evaluated: 2 of 2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mean 0.1000"), std::string::npos) << r.output;
  r = run("eval slam --relations " + (dir / "missing").string() + " --trajectory " +
          (dir / "t.txt").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("missing: error:"), std::string::npos) << r.output;
  r = run("eval slam --relations " + (dir / "r.relations").string());
  EXPECT_EQ(r.status, 2);
}

}  // namespace

// A CARMEN log drawn in the test: the slam tests' room, a drive east and back, exact odometry.
std::string room_log(int scans) {
  std::string log = "# a drive in the test room\n";
  for (int i = 0; i < scans; ++i) {
    const double x = i < scans / 2 ? 0.25 * i : 0.25 * (scans - 1 - i);
    const double theta = i < scans / 2 ? 0.0 : 3.14159265358979323846;
    const storey::slam::Rigid2 pose(x, 0.3, theta);
    storey::LaserScan full =
        storey::slam::test::scan_at(storey::slam::test::test_room(), pose, 20.0, 360);
    log += "FLASER 180";
    for (int b = 0; b < 180; ++b) log += fmt::format(" {:.3f}", full.ranges[90 + b]);
    log += fmt::format(" {0:.4f} {1:.4f} {2:.4f} {0:.4f} {1:.4f} {2:.4f} {3:.3f} test {3:.3f}\n",
                       pose.x(), pose.y(), pose.theta(), 100.0 + i);
  }
  return log;
}

TEST(CliMap, MapsACarmenLogIntoALevelDirectory) {
  const fs::path dir = temp_dir("map");
  write(dir / "room.clf", room_log(40));
  const CommandResult r =
      run("map " + (dir / "room.clf").string() + " -o " + (dir / "maps").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("mapped 40 scans"), std::string::npos) << r.output;
  for (const char* f :
       {"levels.yaml", "level_0.yaml", "level_0.pgm", "level_0_trajectory.png", "trajectory.txt"})
    EXPECT_TRUE(fs::exists(dir / "maps" / f)) << f;
  std::string why;
  const std::optional<std::string> trajectory =
      storey::read_file(dir / "maps" / "trajectory.txt", &why);
  ASSERT_TRUE(trajectory);
  EXPECT_EQ(std::count(trajectory->begin(), trajectory->end(), '\n'), 41);  // and the header
  // Run again over the earlier output: replaced whole.
  EXPECT_EQ(run("map " + (dir / "room.clf").string() + " -o " + (dir / "maps").string()).status, 0);
  // No hidden partial directory is left beside it.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".maps."), std::string::npos) << e.path();
}

TEST(CliMap, BadInputIsAnErrorWithStatus2AndNoOutput) {
  const fs::path dir = temp_dir("map_bad");
  write(dir / "empty.clf", "# nothing\n");
  CommandResult r = run("map " + (dir / "empty.clf").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("empty.clf: error: no laser scans"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  r = run("map " + (dir / "missing.clf").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("missing.clf: error:"), std::string::npos) << r.output;
  // An output directory that holds something else is not overwritten.
  write(dir / "room.clf", room_log(12));
  fs::create_directories(dir / "keep");
  write(dir / "keep" / "precious.txt", "mine");
  r = run("map " + (dir / "room.clf").string() + " -o " + (dir / "keep").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is not a storey map directory"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "keep" / "precious.txt"));
  // Settings out of range point at their line and column.
  write(dir / "bad.yaml", "submaps:\n  resolution: -1\n");
  r = run("map " + (dir / "room.clf").string() + " -o " + (dir / "out").string() + " --config " +
          (dir / "bad.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad.yaml:2:15: error: 'submaps.resolution' must be a number in"),
            std::string::npos)
      << r.output;
}

TEST(CliMap, DamagedLogsAreMappedWithWarnings) {
  const fs::path dir = temp_dir("map_damaged");
  std::vector<std::string> lines;
  {
    const std::string log = room_log(40);
    std::size_t start = 0;
    for (std::size_t end; (end = log.find('\n', start)) != std::string::npos; start = end + 1)
      lines.push_back(log.substr(start, end - start));
  }
  // Scan 10: NaN and negative readings; scan 20: no reading at all; scan 31 before scan 30;
  // the last line cut short, as a log is when the robot's disk filled up.
  const auto replace_ranges = [&](std::size_t line, const std::string& with) {
    std::string& l = lines[line];
    const std::size_t first = l.find(' ', l.find(' ') + 1);  // after "FLASER 180"
    for (int i = 0; i < 3; ++i) {
      const std::size_t end = l.find(' ', first + 1);
      l.replace(first + 1, end - first - 1, with);
    }
  };
  replace_ranges(11, "nan");
  replace_ranges(11, "-1.000");
  {
    std::string& l = lines[21];
    std::vector<std::string> fields;
    std::size_t a = 0;
    for (std::size_t b; (b = l.find(' ', a)) != std::string::npos; a = b + 1)
      fields.push_back(l.substr(a, b - a));
    fields.push_back(l.substr(a));
    for (int i = 2; i < 182; ++i) fields[static_cast<std::size_t>(i)] = "0";
    l.clear();
    for (const std::string& f : fields) l += (l.empty() ? "" : " ") + f;
  }
  std::swap(lines[31], lines[32]);
  lines.back() = lines.back().substr(0, lines.back().size() / 2);
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  text.pop_back();  // and no newline at the end
  write(dir / "damaged.clf", text);
  const CommandResult r =
      run("map " + (dir / "damaged.clf").string() + " -o " + (dir / "maps").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("damaged.clf:41:1: warning: skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("NaN or not positive"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("damaged.clf:33:1: warning: timestamp"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 scan(s) had no usable reading"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mapped 39 scans"), std::string::npos) << r.output;
  std::string why;
  const std::optional<std::string> trajectory =
      storey::read_file(dir / "maps" / "trajectory.txt", &why);
  ASSERT_TRUE(trajectory);
  EXPECT_EQ(std::count(trajectory->begin(), trajectory->end(), '\n'), 40);
  EXPECT_EQ(trajectory->find("nan"), std::string::npos);
}

TEST(CliMap, PrintConfigReadsBack) {
  const fs::path dir = temp_dir("map_config");
  const CommandResult printed = run("map --print-config");
  ASSERT_EQ(printed.status, 0) << printed.output;
  EXPECT_NE(printed.output.find("loop_closure:"), std::string::npos);
  write(dir / "all.yaml", printed.output);
  const CommandResult again = run("map --print-config --config " + (dir / "all.yaml").string());
  EXPECT_EQ(again.output, printed.output);
}

TEST(CliExtract, AMapServerMapBecomesAScriptThatCompiles) {
  const fs::path willow = fs::path(STOREY_SHARED_DATA) / "ros-maps/willow/willow-full.yaml";
  if (!fs::exists(willow)) GTEST_SKIP() << willow << " is missing (../shared/data is needed)";
  const fs::path dir = temp_dir("extract_willow");
  CommandResult r = run("extract " + willow.string() + " -o " + (dir / "building.scene").string() +
                        " --debug-dir " + (dir / "debug").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("extracted 1 level(s):"), std::string::npos) << r.output;
  for (const char* step : {"a_map", "b_threshold", "c_hough", "d_overlaps_removed", "e_joined"})
    EXPECT_TRUE(fs::exists(dir / "debug" / fmt::format("level_0_{}.png", step))) << step;
  r = run("compile " + (dir / "building.scene").string() + " -o " + (dir / "b.glb").string());
  EXPECT_EQ(r.status, 0) << r.output;
  // The script is in storey fmt's layout already.
  r = run("fmt --check " + (dir / "building.scene").string());
  EXPECT_EQ(r.status, 0) << r.output;
  // The same map gives the same bytes.
  const std::string first = *storey::read_file(dir / "building.scene", nullptr);
  r = run("extract " + willow.string() + " -o " + (dir / "again.scene").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(*storey::read_file(dir / "again.scene", nullptr), first);
}

TEST(CliExtract, BadMapsAreErrorsWithStatus2AndNoOutput) {
  const fs::path dir = temp_dir("extract_bad");
  // A map with no known cell: nothing sound to write.
  write(dir / "blank.pgm", "P2\n4 3\n255\n205 205 205 205\n205 205 205 205\n205 205 205 205\n");
  write(dir / "blank.yaml",
        "image: blank.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: "
        "0.65\nfree_thresh: 0.196\n");
  CommandResult r =
      run("extract " + (dir / "blank.yaml").string() + " -o " + (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("blank.yaml: error: no level holds a wall or a floor"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.scene"));
  // A missing image, a wrong resolution.
  write(dir / "noimage.yaml", "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  r = run("extract " + (dir / "noimage.yaml").string() + " -o " + (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
  write(dir / "badres.yaml", "image: blank.pgm\nresolution: -1\norigin: [0, 0, 0]\n");
  r = run("extract " + (dir / "badres.yaml").string() + " -o " + (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("badres.yaml: error: resolution must be positive"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.scene"));
  r = run("extract " + (dir / "missing").string() + " -o " + (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  r = run("extract " + (dir / "blank.yaml").string());
  EXPECT_EQ(r.status, 2) << r.output;
}

// Stairs and ramps from a run's stereo frames: a room with none gives none; a run without
// stereo frames, a model file that is none and one map instead of a directory are errors.
TEST(CliExtract, RunAddsStairsAndRampsAndItsBadInputIsAnError) {
  const fs::path dir = temp_dir("extract_run");
  write(dir / "room.scene",
        "add floor f points=[(-3, -3), (4, -3), (4, 3), (-3, 3)]\n"
        "add wall s from=(-3, -3) to=(4, -3)\nadd wall e from=(4, -3) to=(4, 3)\n"
        "add wall n from=(4, 3) to=(-3, 3)\nadd wall w from=(-3, 3) to=(-3, -3)\n"
        "navigate path p points=[(-2, 0), (2, 0), (2, 1)]\n");
  CommandResult r =
      run("simulate " + (dir / "room.scene").string() + " --path p -o " + (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("map " + (dir / "run").string() + " -o " + (dir / "maps").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("extract " + (dir / "maps").string() + " --run " + (dir / "run").string() + " -o " +
          (dir / "room_building.scene").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("0 stairs, 0 ramps"), std::string::npos) << r.output;

  write(dir / "model.yml", "%YAML:1.0\nsomething: 1\n");
  r = run("extract " + (dir / "maps").string() + " --run " + (dir / "run").string() +
          " --classifier " + (dir / "model.yml").string() + " -o " + (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("model.yml: error: not a storey ground classifier"), std::string::npos)
      << r.output;
  r = run("extract " + (dir / "maps" / "level_0.yaml").string() + " --run " +
          (dir / "run").string() + " -o " + (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--run needs storey map's output directory"), std::string::npos)
      << r.output;
  r = run("simulate " + (dir / "room.scene").string() + " --path p --no-stereo -o " +
          (dir / "blind").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = run("extract " + (dir / "maps").string() + " --run " + (dir / "blind").string() + " -o " +
          (dir / "out.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("has no stereo frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.scene"));
  r = run("train ground-classifier -o " + (dir / "m.yml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--work and -o are required"), std::string::npos) << r.output;
}

TEST(CliEval, SemanticsNeedsTruthMapsAndScene) {
  const CommandResult r = run("eval semantics --maps x");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--truth, --maps and --scene are required"), std::string::npos)
      << r.output;
}

TEST(CliExtract, PrintConfigReadsBackAndErrorsHaveLines) {
  const fs::path dir = temp_dir("extract_config");
  CommandResult r = run("extract --print-config");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("  min_segment_length: 0.5  # m;"), std::string::npos) << r.output;
  write(dir / "all.yaml", r.output);
  const CommandResult again =
      run("extract --config " + (dir / "all.yaml").string() + " --print-config");
  EXPECT_EQ(again.output, r.output);
  write(dir / "bad.yaml", "walls:\n  overlap_width: -1\n  bogus: 2\n");
  r = run("extract --config " + (dir / "bad.yaml").string() + " --print-config");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(
      r.output.find("bad.yaml:2:18: error: 'walls.overlap_width' must be a number at least 0"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("bad.yaml:3:3: error: unknown setting 'walls.bogus'"), std::string::npos)
      << r.output;
}
