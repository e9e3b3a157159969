// The `storey` command as a user runs it: exit statuses, error lines, no partial output
// (compile, check, fmt, export, kinds, render; the stages' commands are in cli_stages_test.cpp).
#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "cli_test_util.hpp"

namespace {

using namespace cli_test;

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

TEST(CliRender, UrisOutsideTheModelsFolderNeedAllowOutsideUris) {
  const auto dir = temp_dir("render_outside_uris");
  std::string quad;
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f})
    quad.append(reinterpret_cast<const char*>(&v), 4);
  write(dir / "quad.bin", quad);
  fs::create_directories(dir / "model");
  write(dir / "model" / "m.gltf", R"({"asset": {"version": "2.0"},
    "buffers": [{"byteLength": 48, "uri": "../quad.bin"}],
    "bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
    "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]})");
  const std::string model = (dir / "model" / "m.gltf").string();
  CommandResult r = run("render " + model + " --size 32x24 -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(model + ": error: uri '../quad.bin' names a file outside the model's "
                                  "folder"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  r = run("render " + model + " --allow-outside-uris --size 32x24 -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "frame_000000.png"));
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

// A real image that claims 100000 x 100000 pixels: one error line and status 2 (OpenCV's
// assertion reached the user).
TEST(CliRender, SideBySideRealImagePastThePixelLimitIsAClearError) {
  const auto dir = temp_dir("render_compare_hostile");
  write(dir / "a.scene", kRenderScene);
  std::string png = "\x89PNG\r\n\x1a\n";
  png +=
      std::string("\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\x02\0\0\0\x27\x30\x9c\x9f", 25);
  png += std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  write(dir / "big.png", png);
  write(dir / "poses.txt", "big.png 3 0.5 1.6 90 10 0\n");
  const CommandResult r =
      run("render " + (dir / "a.scene").string() + " --compare " + (dir / "poses.txt").string() +
          " --size 40x30 -o " + (dir / "side").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(
      r.output.find((dir / "big.png").string() +
                    ": error: the image is 100000 x 100000 pixels; at most 268435456 are read"),
      std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("OpenCV"), std::string::npos) << r.output;
}

}  // namespace
