// The stages' commands as a user runs them: simulate, map, extract, eval; exit statuses, error
// lines, no partial output.
#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "../slam/slam_test_util.hpp"
#include "cli_test_util.hpp"

using namespace cli_test;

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

// storey plan writes a script that includes the world and adds a path the simulator drives;
// a world it cannot survey is status 2 with the place named, and no script.
TEST(CliPlan, WritesAPathTheSimulatorDrivesAndNamesWhatItCannotReach) {
  const auto dir = temp_dir("plan");
  const std::string rooms =
      "add level ground z=0 height=2.8\n"
      "add floor f points=[(0, 0), (10, 0), (10, 5), (0, 5)]\n"
      "add wall s from=(0, 0) to=(10, 0)\n"
      "add wall e from=(10, 0) to=(10, 5)\n"
      "add wall n from=(10, 5) to=(0, 5)\n"
      "add wall w from=(0, 5) to=(0, 0)\n"
      "add wall middle from=(5, 0) to=(5, 5)\n";
  fs::create_directories(dir / "worlds");
  write(dir / "worlds" / "rooms.scene", rooms + "add door d wall=middle offset=2.5 open=90\n");
  CommandResult r = run("plan " + (dir / "worlds" / "rooms.scene").string() + " -o " +
                        (dir / "plan.scene").string() + " --name tour --speed 0.5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("path tour"), std::string::npos) << r.output;
  std::string why;
  const std::string text = storey::read_file(dir / "plan.scene", &why).value_or("");
  EXPECT_NE(text.find("include \"worlds/rooms.scene\""), std::string::npos) << text;
  EXPECT_NE(text.find("navigate path tour level=ground speed=0.50 points=["), std::string::npos)
      << text;
  r = run("simulate " + (dir / "plan.scene").string() + " --path tour --no-stereo -o " +
          (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Without the door, the east room cannot be reached.
  write(dir / "worlds" / "closed.scene", rooms);
  r = run("plan " + (dir / "worlds" / "closed.scene").string() + " -o " +
          (dir / "closed-plan.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("closed.scene: error: a room of"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "closed-plan.scene"));
  // The world itself is never written over.
  r = run("plan " + (dir / "worlds" / "rooms.scene").string() + " -o " +
          (dir / "worlds" / "rooms.scene").string());
  EXPECT_EQ(r.status, 2) << r.output;
  r = run("plan " + (dir / "worlds" / "rooms.scene").string() + " -o " +
          (dir / "p.scene").string() + " --start 1 2 3");
  EXPECT_NE(r.status, 0) << r.output;
}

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

TEST(CliEval, SlamAteAgainstAPoseFileByTimeOrByIndex) {
  const auto dir = temp_dir("eval_poses");
  // The estimate is the reference moved by a rigid motion (a quarter turn and 1 m): no error.
  write(dir / "t.txt", "10 1 0 1.5707963\n11 1 1 1.5707963\n12 1 2 1.5707963\n13 1 3 1.5707963\n");
  write(dir / "ref.txt", "10 0 0 0\n11 -1 0 0\n12 -2 0 0\n13 -3 0 0\n");
  CommandResult r = run("eval slam --trajectory " + (dir / "t.txt").string() + " --truth-poses " +
                        (dir / "ref.txt").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("poses paired: 4 of 4 (by time)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rms 0.0000"), std::string::npos) << r.output;
  // A reference without a clock (all 0) is paired by index; as a CARMEN log, its scans' poses.
  write(dir / "ref.log",
        "FLASER 3 1 1 1 0 0 0 0 0 0 0 h 0\nFLASER 3 1 1 1 0 0 0 -1 0 0 0 h 0\n"
        "FLASER 3 1 1 1 0 0 0 -2 0 0 0 h 0\nFLASER 3 1 1 1 0 0 0 -3.4 0 0 0 h 0\n");
  r = run("eval slam --trajectory " + (dir / "t.txt").string() + " --truth-poses " +
          (dir / "ref.log").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("poses paired: 4 of 4 (by index: no usable clock)"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("rms 0.0000"), std::string::npos) << r.output;
  // Neither by time nor by index: an error that says why.
  write(dir / "short.log", "FLASER 3 1 1 1 0 0 0 0 0 0 0 h 0\nFLASER 3 1 1 1 0 0 0 -1 0 0 0 h 0\n");
  r = run("eval slam --trajectory " + (dir / "t.txt").string() + " --truth-poses " +
          (dir / "short.log").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("short.log: error: the reference has no clock"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("4 poses cannot be paired with 2 by index"), std::string::npos)
      << r.output;
  r = run("eval slam --truth-poses " + (dir / "ref.txt").string());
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

TEST(CliMap, HostileLogsAreStatus2WithoutOutputOrWarningsWithAMap) {
  const fs::path dir = temp_dir("map_hostile");
  // One line of 17 MiB: rejected without holding it, and no map directory.
  write(dir / "long.clf", "FLASER 3 " + std::string(17 << 20, '1') + "\n");
  CommandResult r = run("map " + (dir / "long.clf").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("long.clf:1:1: error: line longer than 16777216 bytes"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A map larger than mapping.max_map_cells is an error naming it.
  write(dir / "room.clf", room_log(20));
  write(dir / "small.yaml", "mapping:\n  max_map_cells: 10000\n");
  r = run("map " + (dir / "room.clf").string() + " -o " + (dir / "out").string() + " --config " +
          (dir / "small.yaml").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: a submap would grow beyond mapping.max_map_cells"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // One scan's odometry 1000 m off: a warning at its line, and the map of the room.
  std::string log = room_log(20), jumped;
  std::size_t start = 0, line = 0, jump_line = 0;
  for (std::size_t end; (end = log.find('\n', start)) != std::string::npos; start = end + 1) {
    std::string l = log.substr(start, end - start);
    ++line;
    if (l.rfind("FLASER", 0) == 0 && jump_line == 0 && line > 10) {
      std::vector<std::string> f;
      for (std::size_t a = 0, b = 0; b != std::string::npos; a = b + 1)
        f.push_back(l.substr(a, (b = l.find(' ', a)) - a));
      const std::size_t n = std::stoul(f[1]);
      f[2 + n] = f[5 + n] = "1000";
      l.clear();
      for (const std::string& x : f) l += (l.empty() ? "" : " ") + x;
      jump_line = line;
    }
    jumped += l + "\n";
  }
  write(dir / "jump.clf", jumped);
  r = run("map " + (dir / "jump.clf").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(fmt::format("jump.clf:{}:1: warning: odometry moves", jump_line)),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "level_0.pgm"));
  // The room is 12 x 8 m: its map is the room's size, not a kilometre's.
  std::string why;
  const std::optional<std::string> pgm = storey::read_file(dir / "out" / "level_0.pgm", &why);
  ASSERT_TRUE(pgm) << why;
  EXPECT_LT(pgm->size(), 2000000u);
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
  EXPECT_NE(r.output.find("badres.yaml:2:13: error: resolution must be a number in 0.0001 .. 100"),
            std::string::npos)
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
  EXPECT_NE(
      r.output.find("model.yml: error: not a ground classifier (no storey_ground_classifier node)"),
      std::string::npos)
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
      r.output.find("bad.yaml:2:18: error: 'walls.overlap_width' must be a number in 0 .. 1000"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("bad.yaml:3:3: error: unknown setting 'walls.bogus'"), std::string::npos)
      << r.output;
}

namespace {

// Hostile input to the stages' commands: each a clear diagnostic and status 2, never "a bug",
// and no output file.
TEST(CliHostile, BrokenMapsAndNumbersAreInputErrors) {
  const auto dir = temp_dir("hostile");
  // A 3 x 3 PGM: a free room with walls.
  std::string pgm = "P5\n3 3\n255\n";
  for (int i = 0; i < 9; ++i) pgm += static_cast<char>(i == 4 ? 254 : 0);
  write(dir / "m.pgm", pgm);
  const auto extract_with = [&](const std::string& yaml) {
    write(dir / "m.yaml", yaml);
    return run("extract " + (dir / "m.yaml").string() + " -o " + (dir / "out.scene").string());
  };
  for (const char* yaml :
       {"image: m.pgm\nresolution: .inf\norigin: [0, 0, 0]\n",
        "image: m.pgm\nresolution: 0.05\norigin: [.nan, 0, 0]\n",
        "image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.1\n"
        "free_thresh: 0.6\n"}) {
    const CommandResult r = extract_with(yaml);
    EXPECT_EQ(r.status, 2) << yaml << r.output;
    EXPECT_NE(r.output.find("m.yaml:"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("a bug"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out.scene"));
  }
  const CommandResult nan = run("map --resolution nan --print-config");
  EXPECT_EQ(nan.status, 2) << nan.output;
  EXPECT_NE(nan.output.find("--resolution: Value nan is not a finite number"), std::string::npos)
      << nan.output;
}

}  // namespace
