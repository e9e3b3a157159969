// The command line's promises about files: no command writes over one of its inputs, a set of
// outputs is written whole or not at all (a full disk included), and a SIGINT or SIGTERM leaves
// no temporary file behind.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "cli_test_util.hpp"

namespace {

using namespace cli_test;

std::string contents(const fs::path& file) {
  std::string why;
  return storey::read_file(file, &why).value_or("<unreadable>");
}

// Names under `dir` (recursively) of temporaries: ".NAME.PID.partial", ".NAME.tmp.XXXXXX",
// ".NAME.PID.tmp.mp4".
std::vector<std::string> temporaries_under(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".partial") != std::string::npos || name.find(".tmp") != std::string::npos)
      found.push_back(e.path().string());
  }
  return found;
}

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

TEST(CliSafety, NoCommandWritesOverItsInput) {
  const auto dir = temp_dir("safety_inputs");
  write(dir / "plant.obj", kTriangle);
  write(dir / "a.scene",
        "add floor f points=[(0, 0), (4, 0), (4, 4), (0, 4)]\n"
        "add model p file=\"plant.obj\" at=(1, 1)\n");
  write(dir / "m.pgm", "P2\n4 3\n255\n0 254 254 254\n0 254 254 254\n0 0 0 0\n");
  write(dir / "m.yaml",
        "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n");
  const std::string obj = contents(dir / "plant.obj");
  const std::string scene = contents(dir / "a.scene");
  const std::string pgm = contents(dir / "m.pgm");
  const std::string yaml = contents(dir / "m.yaml");
  struct Case {
    std::string args, expected;
  };
  const std::string d = dir.string() + "/";
  const std::vector<Case> cases = {
      {"export " + d + "a.scene -o " + d + "plant.obj", "over the input"},
      {"compile " + d + "a.scene -o " + d + "sub/../a.scene.glb", ""},  // not an input: written
      {"extract " + d + "m.yaml -o " + d + "m.pgm", "is the input"},
      {"extract " + d + "m.yaml -o " + d + "m.yaml", "is the input"},
      {"simulate " + d + "a.scene --path p -o " + dir.string(), "would replace the input"},
      {"map " + d + " -o " + dir.parent_path().string(), "would replace the input"},
  };
  for (const Case& c : cases) {
    const CommandResult r = run(c.args);
    if (c.expected.empty()) continue;
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.args << "\n" << r.output;
  }
  EXPECT_EQ(contents(dir / "plant.obj"), obj);
  EXPECT_EQ(contents(dir / "a.scene"), scene);
  EXPECT_EQ(contents(dir / "m.pgm"), pgm);
  EXPECT_EQ(contents(dir / "m.yaml"), yaml);
  // Through a hard link, too.
  fs::create_hard_link(dir / "m.pgm", dir / "link.pgm");
  const CommandResult linked = run("extract " + d + "m.yaml -o " + d + "link.pgm");
  EXPECT_EQ(linked.status, 2) << linked.output;
  EXPECT_EQ(contents(dir / "m.pgm"), pgm);
}

TEST(CliSafety, ExportWritesItsFilesTogetherOrNone) {
  const auto dir = temp_dir("safety_export");
  write(dir / "a.scene",
        "add material m pattern=tiles\n"
        "add floor f points=[(0, 0), (4, 0), (4, 4), (0, 4)] material=m\n");
  // -o names a directory: nothing is written beside it (no .mtl, no texture).
  fs::create_directories(dir / "taken.obj");
  const CommandResult r =
      run("export " + (dir / "a.scene").string() + " -o " + (dir / "taken.obj").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "taken.mtl"));
  EXPECT_FALSE(fs::exists(dir / "taken_texture0.png"));
  EXPECT_TRUE(temporaries_under(dir).empty());
  // STL and PLY have no textures: none is written for them.
  for (const char* ext : {".stl", ".ply"}) {
    const fs::path out = dir / (std::string("mesh") + ext);
    const CommandResult ok = run("export " + (dir / "a.scene").string() + " -o " + out.string());
    ASSERT_EQ(ok.status, 0) << ok.output;
    EXPECT_FALSE(fs::exists(dir / "mesh_texture0.png")) << ext;
  }
  const CommandResult obj =
      run("export " + (dir / "a.scene").string() + " -o " + (dir / "mesh.obj").string());
  ASSERT_EQ(obj.status, 0) << obj.output;
  EXPECT_TRUE(fs::exists(dir / "mesh.mtl"));
  EXPECT_TRUE(fs::exists(dir / "mesh_texture0.png"));  // OBJ does use them
}

// Runs `storey ARGS` in `dir`, sends it `signal_number` after `delay`, and returns its wait status.
int interrupted_run(const std::string& args, int signal_number, std::chrono::milliseconds delay) {
  const pid_t child = ::fork();
  if (child == 0) {
    const std::string command =
        std::string("exec ") + STOREY_BINARY + " " + args + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(delay);
  ::kill(child, signal_number);
  int status = 0;
  ::waitpid(child, &status, 0);
  return status;
}

TEST(CliSafety, ASignalLeavesNoTemporaryOutput) {
  const auto dir = temp_dir("safety_signal");
  const fs::path world = fs::path(STOREY_SOURCE_DIR) / "examples/test-site/test-site.scene";
  ASSERT_TRUE(fs::exists(world)) << world;
  // simulate stages its dataset in a hidden directory; render encodes its video in a hidden file.
  for (int signal_number : {SIGTERM, SIGINT}) {
    const int status = interrupted_run(
        "simulate " + world.string() + " --path survey -o " + (dir / "run").string(), signal_number,
        std::chrono::milliseconds(1500));
    ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before the signal: make it longer";
    EXPECT_EQ(WTERMSIG(status), signal_number);
    EXPECT_FALSE(fs::exists(dir / "run"));
    EXPECT_TRUE(temporaries_under(dir).empty()) << temporaries_under(dir).front();
  }
  const int status = interrupted_run("render " + world.string() +
                                         " --path survey --size 320x240 --no-color --video " +
                                         (dir / "walk.mp4").string(),
                                     SIGTERM, std::chrono::milliseconds(2500));
  ASSERT_TRUE(WIFSIGNALED(status)) << "the render ended before the signal: make it longer";
  EXPECT_FALSE(fs::exists(dir / "walk.mp4"));
  EXPECT_TRUE(temporaries_under(dir).empty()) << temporaries_under(dir).front();
}

TEST(CliSafety, AVideoOnAFullDiskIsAnErrorAndNoFile) {
  const auto dir = temp_dir("safety_full");
  write(dir / "a.scene",
        "add floor f points=[(0, 0), (6, 0), (6, 4), (0, 4)]\n"
        "add wall w from=(0, 4) to=(6, 4)\n"
        "navigate path p speed=0.5 fps=25 points=[(1, 1), (5, 1), (5, 3), (1, 3)]\n");
  fs::create_directories(dir / "small");
  // A 64 KiB filesystem of its own (a mount namespace: root, or a user namespace).
  const std::string mount = (getuid() == 0 ? "unshare -m" : "unshare -rm");
  const std::string probe = mount + " sh -c 'mount -t tmpfs -o size=64k tmpfs " +
                            (dir / "small").string() + "' >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (no mount namespace): full disk not tried";
  const std::string command = mount + " sh -c 'mount -t tmpfs -o size=64k tmpfs " +
                              (dir / "small").string() + " && " + STOREY_BINARY + " render " +
                              (dir / "a.scene").string() + " --path p --size 640x480 --video " +
                              (dir / "small" / "walk.mp4").string() + " ; echo status=$? ; ls -a " +
                              (dir / "small").string() + "' 2>&1";
  const std::string output = run_shell(command).output;
  EXPECT_NE(output.find("status=2"), std::string::npos) << output;
  EXPECT_NE(output.find("walk.mp4: error:"), std::string::npos) << output;
  EXPECT_EQ(output.find("walk.mp4\n"), std::string::npos) << output;  // no video left
  EXPECT_EQ(output.find(".tmp"), std::string::npos) << output;        // no temporary left
}

TEST(CliSafety, AWalkthroughIsPlannedBeforeItsFramesAreMade) {
  const auto dir = temp_dir("safety_frames");
  write(dir / "a.scene", "add floor f points=[(0, 0), (6, 0), (6, 4), (0, 4)]\n");
  // 5 * 10^5 s at 1000 frames/s: 5 * 10^8 cameras, refused before one is made.
  write(dir / "long.txt", "0 1 1 1.6 0 0 0\n500000 5 3 1.6 90 0 0\n");
  const CommandResult r =
      run("render " + (dir / "a.scene").string() + " --trajectory " + (dir / "long.txt").string() +
          " --fps 1000 -o " + (dir / "frames").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("long.txt: error: the walkthrough would have 500000001 frames"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("at most 1000000 are allowed"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "frames" / "color_000000.png"));
}

}  // namespace
