#include "storey/sim/ground_worlds.hpp"

#include <fmt/format.h>

#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/sim/simulate.hpp"

#include "draw.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace storey::sim {
namespace {

// The corridor and its flight, as drawn: the flight along +x from x = start, centred on
// y = centre, up to the high level at `height`; the corridor `half` wide either side of y = 0,
// from x = 0 to `end`.
struct Corridor {
  bool stairs = false;
  double rise = 0.0, length = 0.0, width = 0.0, tread = 0.0, slope = 0.0;
  int count = 0;
  double height = 0.0, half = 0.0, centre = 0.0, start = 0.0, top = 0.0, end = 0.0;
};

Corridor draw_corridor(Draw& draw, bool stairs) {
  Corridor c;
  c.stairs = stairs;
  double& rise = c.rise;
  double& length = c.length;
  double& width = c.width;
  double& tread = c.tread;
  double& slope = c.slope;
  int& count = c.count;
  if (stairs) {
    count = draw.integer(3, 9);
    // The simulated robot climbs at most 0.25 m within 0.4 m ahead of its middle: steeper
    // stairs stop it (the test site's are 0.167 over 0.28).
    tread = draw.uniform(0.26, 0.36);
    rise = draw.uniform(0.13, std::min(0.18, 0.58 * tread));
    width = draw.uniform(0.9, 2.0);
    length = count * tread;
  } else {
    slope = draw.uniform(3.0, 12.0) * kRadiansPerDegree;
    rise = std::min(draw.uniform(0.25, 0.9), 8.0 * std::tan(slope));
    width = draw.uniform(1.0, 2.2);
    length = rise / std::tan(slope);
  }
  c.height = stairs ? rise * count : rise;
  c.half = std::max(width / 2.0, draw.uniform(0.9, 2.4));  // the corridor's
  c.centre = draw.uniform(-c.half + width / 2.0, c.half - width / 2.0);
  c.start = draw.uniform(3.5, 6.0);
  c.top = c.start + length;
  c.end = c.top + draw.uniform(3.0, 5.0);

  return c;
}

// The materials, the levels, the floors, the corridor's walls and the flight.
std::string shell_script(Draw& draw, unsigned long long seed, const Corridor& c) {
  const std::vector<std::string> floors = {"tiles", "carpet", "concrete", "wood", "dull"};
  const std::vector<std::string> flights = {"concrete", "wood", "tiles", "carpet"};
  const std::vector<std::string> walls = {"plaster", "brick", "paint"};
  const double height = c.height, half = c.half, centre = c.centre, start = c.start, top = c.top,
               end = c.end, width = c.width, length = c.length, tread = c.tread;
  const int count = c.count;
  std::string s = fmt::format(
      "# Generated for the stairs and ramps classifier (storey train ground-classifier), seed "
      "{}.\nadd material paint color=({:.2f}, {:.2f}, {:.2f}) pattern=plaster size=(1.5, 1.5)\n"
      "add material dull color=({:.2f}, {:.2f}, {:.2f}) pattern=none\n"
      "add level low z=0 height=3\nadd level high z={:.4f} height=3\n",
      seed, draw.uniform(0.5, 0.95), draw.uniform(0.5, 0.95), draw.uniform(0.5, 0.95),
      draw.uniform(0.3, 0.7), draw.uniform(0.3, 0.7), draw.uniform(0.3, 0.7), height);
  s += fmt::format(
      "add floor low_floor level=low points=[(0, {0:.3f}), ({1:.3f}, {0:.3f}), ({1:.3f}, "
      "{2:.3f}), (0, {2:.3f})] material={3}\n",
      -half, top, half, draw.pick(floors));
  s += fmt::format(
      "add floor high_floor level=high points=[({1:.3f}, {0:.3f}), ({2:.3f}, {0:.3f}), "
      "({2:.3f}, {3:.3f}), ({1:.3f}, {3:.3f})] thickness={4:.3f} material={5}\n",
      -half, top, end, half, height + 0.05, draw.pick(floors));
  const std::string wall = draw.pick(walls);
  const double wall_height = height + 3.0;
  s += fmt::format(
      "add wall south level=low from=(0, {0:.3f}) to=({1:.3f}, {0:.3f}) height={3:.3f} "
      "material={4}\nadd wall north level=low from=(0, {2:.3f}) to=({1:.3f}, {2:.3f}) "
      "height={3:.3f} material={4}\nadd wall west level=low from=(0, {0:.3f}) to=(0, {2:.3f}) "
      "height={3:.3f} material={4}\nadd wall east level=low from=({1:.3f}, {0:.3f}) to=({1:.3f}, "
      "{2:.3f}) height={3:.3f} material={4}\n",
      -half - 0.075, end, half + 0.075, wall_height, wall);
  if (c.stairs) {
    s += fmt::format(
        "add stairs flight level=low to=high at=({:.3f}, {:.3f}) yaw=0 count={} tread={:.3f} "
        "width={:.3f} material={}\n",
        start, centre, count, tread, width, draw.pick(flights));
  } else {
    s += fmt::format(
        "add ramp flight level=low to=high at=({:.3f}, {:.3f}) yaw=0 length={:.3f} width={:.3f} "
        "material={}\n",
        start, centre, length, width, draw.pick(flights));
  }
  return s;
}

// A threshold on the way (flat to the classifier), and clutter along the walls.
std::string clutter_script(Draw& draw, const Corridor& c) {
  const double half = c.half, centre = c.centre, start = c.start;
  std::string s;
  if (draw.chance(0.3))
    s += fmt::format(
        "add step bump level=low at=({:.3f}, 0) yaw=0 rise={:.3f} width={:.3f} "
        "depth=0.15\n",
        draw.uniform(1.5, start - 1.2), draw.uniform(0.02, 0.05), 2.0 * half);
  const int clutter = draw.integer(0, 3);
  for (int i = 0; i < clutter; ++i) {
    const bool side = draw.chance(0.5);
    const double y = side ? half - 0.3 : -half + 0.3;
    if (std::abs(y - centre) < 0.9) continue;
    const double x = draw.uniform(0.8, start - 0.6);
    s += fmt::format(
        "add box clutter{} level=low at=({:.3f}, {:.3f}) size=({:.2f}, 0.4, {:.2f}) "
        "material=wood\n",
        i, x, y, draw.uniform(0.3, 0.9), draw.uniform(0.3, 1.0));
  }
  return s;
}

// Furniture beside the way on both levels and against the far wall, where the robot turns (flat
// ground to the classifier, however tall and cluttered).
std::string furniture_script(Draw& draw, const Corridor& c) {
  const double half = c.half, centre = c.centre, start = c.start, top = c.top, end = c.end;
  std::string s;
  struct Piece {
    const char* kind;
    double width, depth;
  };
  const std::vector<Piece> pieces = {
      {"desk", 1.6, 0.8}, {"chair", 0.45, 0.45}, {"cabinet", 0.8, 0.45}, {"shelf", 0.9, 0.35}};
  const int furniture = draw.integer(1, 4);
  for (int i = 0; i < furniture; ++i) {
    const Piece& p = draw.pick(pieces);
    const int where = draw.integer(0, 2);  // 0 low level, 1 high level, 2 the far wall
    const bool north = draw.chance(0.5);
    const double x_low = 0.8 + p.width / 2, x_high = start - 1.0 - p.width / 2;
    const double h_low = top + 0.5 + p.width / 2, h_high = end - 1.6 - p.width / 2;
    if (where == 2) {
      if (p.depth > 0.5) continue;
      const double y = draw.uniform(-half + p.width / 2 + 0.1, half - p.width / 2 - 0.1);
      if (std::abs(y - centre) < p.width / 2 + 0.5) continue;  // beside where the robot turns
      s += fmt::format("add {} furniture{} level=high at=({:.3f}, {:.3f}) yaw=180\n", p.kind, i,
                       end - 0.1 - p.depth / 2, y);
      continue;
    }
    const double y = north ? half - 0.05 - p.depth / 2 : -half + 0.05 + p.depth / 2;
    const double lo = where == 0 ? x_low : h_low, hi = where == 0 ? x_high : h_high;
    if (std::abs(y - centre) < p.depth / 2 + 0.75 || hi <= lo) continue;
    s += fmt::format("add {} furniture{} level={} at=({:.3f}, {:.3f}) yaw={}\n", p.kind, i,
                     where == 0 ? "low" : "high", draw.uniform(lo, hi), y, north ? 0 : 180);
  }
  return s;
}

// The path `drive`: up the flight, turn at the far wall, back down, back to the start.
std::string drive_script(Draw& draw, const Corridor& c) {
  const double half = c.half, centre = c.centre, start = c.start, top = c.top, end = c.end;
  std::string s;
  const double j = std::min(0.3, half - 0.6);
  s += fmt::format(
      "navigate path drive level=low eye=1.0 pitch=-25 points=[\n  (0.8, {:.3f}),\n  ({:.3f}, "
      "{:.3f}),\n  ({:.3f}, {:.3f}),\n  ({:.3f}, {:.3f}),\n  ({:.3f}, {:.3f}),\n  ({:.3f}, "
      "{:.3f}),\n  (0.9, {:.3f}),\n]\n",
      std::clamp(centre + draw.uniform(-j, j), -half + 0.5, half - 0.5), start - 1.6,
      centre + draw.uniform(-0.2, 0.2), start - 0.5, centre, end - 1.0, centre, top + 0.8, centre,
      start - 1.2, centre + draw.uniform(-0.2, 0.2),
      std::clamp(centre + draw.uniform(-j, j), -half + 0.5, half - 0.5));
  return s;
}

// The robot's speed and the sensors' noise and mount, drawn.
void draw_options(Draw& draw, SimOptions* out) {
  SimOptions& settings = *out;
  settings.robot.speed = draw.uniform(0.25, 0.4);
  settings.stereo.rate = 4.0;
  settings.stereo.disparity_sigma = draw.uniform(0.05, 0.25);
  settings.stereo.texture_threshold = draw.uniform(2.0, 4.5);
  settings.imu.angle_sigma = draw.uniform(0.1, 0.4) * kRadiansPerDegree;
  settings.imu.angle_bias_sigma = draw.uniform(0.1, 0.5) * kRadiansPerDegree;
  settings.calibration.camera.camera_to_robot.z = draw.uniform(0.95, 1.05);
  settings.calibration.camera.camera_to_robot.pitch = draw.uniform(22.0, 28.0) * kRadiansPerDegree;
}

}  // namespace

GroundWorld make_ground_world(unsigned long long seed) {
  Draw draw(seed);
  GroundWorld w;
  w.element = seed % 2 == 1 ? "stairs" : "ramp";
  const Corridor c = draw_corridor(draw, w.element == "stairs");
  w.script = shell_script(draw, seed, c);
  w.script += clutter_script(draw, c);
  w.script += furniture_script(draw, c);
  w.script += drive_script(draw, c);
  draw_options(draw, &w.options);
  return w;
}

bool ensure_ground_world(unsigned long long seed, const std::filesystem::path& directory,
                         const renderer::EglOptions& egl,
                         const std::function<void(double)>& progress, DiagnosticList& diagnostics) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(directory / "run" / "dataset.yaml", ec)) return true;
  const GroundWorld world = make_ground_world(seed);
  std::filesystem::create_directories(directory, ec);
  std::string why;
  if (ec || !write_file_atomically(directory / "world.scene", world.script, &why)) {
    diagnostics.error({directory.string(), 0, 0},
                      "cannot write the world: " + (ec ? ec.message() : why));
    return false;
  }
  SimulateRequest request;
  request.world = directory / "world.scene";
  request.path = "drive";
  request.output = directory / "run";
  request.seed = seed;
  request.options = world.options;
  request.egl = egl;
  request.progress = progress;
  SimulateReport report;
  return simulate(request, &report, diagnostics);
}

}  // namespace storey::sim
