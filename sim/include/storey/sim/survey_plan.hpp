// Survey paths planned from a world script (issue 20): a closed tour for the simulated robot
// that sees every part of every level it can reach, through doors and up and down stairs, ramps
// and steps, with a margin from walls and furniture, so that a world needs no hand-written
// waypoints.
//
// The plan works on the world's triangles as the simulator's robot meets them, glass included:
// - Ground: a grid of vertical rays (SurveyPlanOptions::cell apart) finds every near-level
//   surface with the robot's headroom over it; neighbouring cells join where the robot steps
//   from one to the other (at most max_step up or down). Short level rays at the heights the
//   simulator's collision rays have find walls, leaves and furniture sides.
// - Clearance: each ground cell's distance (along the ground) to the nearest cell it cannot go
//   on. The robot drives where it is at least pass_clearance, and turns where it is at least
//   turn_clearance, if it can.
// - Viewpoints: a greedy cover of the levels' floors, each cell within `reach` of a viewpoint
//   that sees it along the floor (walls and furniture block the view).
// - Order: a closed tour of the viewpoints from the start, shortest over the ground's
//   distances (nearest neighbour, then 2-opt), so that it comes back through the levels it
//   passed (each level between the start's and the furthest is entered twice) and ends where
//   it began (a loop to close); each leg follows the ground's cheapest path (clearance bought
//   with length), pulled straight where the straight line keeps pass_clearance.
//
// A level the start cannot reach, or a room of a level that no door opens (a floor area of at
// least min_unreached_area the tour cannot enter), is an error naming the level and the place.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/model.hpp"
#include "storey/script/scene.hpp"

namespace storey::sim {

struct SurveyPlanOptions {
  double cell = 0.1;                // m, the ground grid
  double robot_height = 0.8;        // m of headroom the robot needs
  double max_step = 0.25;           // m up or down between neighbouring cells (RobotOptions)
  double max_slope_deg = 30.0;      // steeper surfaces are no ground
  double pass_clearance = 0.32;     // m either side of its middle where it drives
  double turn_clearance = 0.55;     // m: where it turns, where the ground allows
  double reach = 2.5;               // m: every floor cell within this of a viewpoint that sees it
  double min_unreached_area = 1.0;  // m^2: a floor area this large the tour cannot enter fails
  // Where the tour starts and ends: a point on `start_level` (the first level of the scene when
  // empty); without one, the viewpoint of most clearance on that level.
  std::optional<Eigen::Vector2d> start;
  std::string start_level;
};

struct SurveyPlan {
  std::string level;                    // the level it starts on
  std::vector<Eigen::Vector3d> points;  // waypoints; z is the ground's under them
  std::vector<std::string> levels;      // the levels in the order the tour enters them
  int viewpoints = 0;
  double length = 0.0;    // m, the waypoints joined by straight lines
  double coverage = 0.0;  // of the reachable floor cells, those a viewpoint sees
};

// Plans over a loaded scene and its compiled model (renderer::load_model of the scene's glb).
// Returns std::nullopt with errors in `diagnostics` where the world cannot be surveyed.
std::optional<SurveyPlan> plan_survey(const script::Scene& scene, const renderer::Model& model,
                                      const SurveyPlanOptions& options,
                                      DiagnosticList& diagnostics);

// The same from a world script's file: loads it and compiles it first.
std::optional<SurveyPlan> plan_survey_of_file(const std::filesystem::path& world,
                                              const SurveyPlanOptions& options,
                                              DiagnosticList& diagnostics);

// The plan as a scene script: `include` of the world (by `world_reference`, a path relative to
// the script's own folder) and `navigate path NAME level=... [speed=...] points=[...]`.
std::string format_survey_script(const SurveyPlan& plan, const std::string& world_reference,
                                 const std::string& name, std::optional<double> speed);

}  // namespace storey::sim
