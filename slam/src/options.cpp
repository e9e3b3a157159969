#include "storey/slam/options.hpp"

#include "storey/core/angles.hpp"
#include "storey/core/settings_table.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <limits>

namespace storey::slam {
namespace {

using Key = detail::SettingKey<MappingOptions>;

const std::vector<Key>& keys() {
  static const std::vector<Key> list = {
      {"filter", "min_range", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.min_range, nullptr};
       },
       "m; shorter readings are dropped (the robot itself)"},
      {"filter", "max_range", 1, 0.1, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.max_range, nullptr};
       },
       "m; longer readings (and the laser's own maximum) are rays with no return"},
      {"filter", "missing_data_ray_length", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.missing_data_ray_length, nullptr};
       },
       "m; how far a ray with no return clears the grid"},
      {"filter", "voxel_size", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.voxel_size, nullptr};
       },
       "m; scan matching uses one point per voxel of this size"},
      {"filter", "min_node_distance", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.min_node_distance, nullptr};
       },
       "m; a scan joins the map when the robot moved this far since the last one that "
       "did"},
      {"filter", "min_node_angle_deg", kRadiansPerDegree, 0, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.min_node_angle, nullptr};
       },
       "deg; or turned this much"},
      {"filter", "max_node_interval", 1, 0, 100000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.max_node_interval, nullptr};
       },
       "s; or this long passed (others are matched for their pose only)"},
      {"filter", "max_odometry_step", 1, 0.01, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.max_odometry_step, nullptr};
       },
       "m; odometry moving further between two scans (or a laser mounted further from the "
       "robot) is a fault of the log: a warning, and no motion"},
      {"filter", "max_odometry_turn_deg", kRadiansPerDegree, 0.1, 180,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.filter.max_odometry_turn, nullptr};
       },
       "deg; or turning more (180: any finite turn)"},
      {"submaps", "resolution", 1, 0.005, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.grid.resolution, nullptr};
       },
       "m per cell"},
      {"submaps", "hit_probability", 1, 0.5, 0.99,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.grid.hit_probability, nullptr};
       },
       "a cell at a laser return (Cartographer: 0.55)"},
      {"submaps", "miss_probability", 1, 0.01, 0.5,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.grid.miss_probability, nullptr};
       },
       "a cell a ray passes through (Cartographer: 0.49)"},
      {"submaps", "min_probability", 1, 0.01, 0.5,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.grid.min_probability, nullptr};
       },
       "probabilities are kept within [min, max]"},
      {"submaps", "max_probability", 1, 0.5, 0.99,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.grid.max_probability, nullptr};
       },
       ""},
      {"submaps", "scans_per_submap", 1, 2, 100000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.local.scans_per_submap};
       },
       "scans in each submap; a new one starts when the newest is half full"},
      {"local_matching", "linear_window", 1, 0, 10,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.search.linear_window, nullptr};
       },
       "m; the correlative search covers +- this around odometry's prediction"},
      {"local_matching", "angular_window_deg", kRadiansPerDegree, 0, 180,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.search.angular_window, nullptr};
       },
       "deg; and +- this in heading"},
      {"local_matching", "angular_step_range", 1, 0.1, 1e9,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.search.angular_step_range, nullptr};
       },
       "m; the heading step moves a point this far by one cell (nearer points keep it "
       "finer)"},
      {"local_matching", "max_angular_step_deg", kRadiansPerDegree, 0.01, 10,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.search.max_angular_step, nullptr};
       },
       "deg; the heading step, also kept below one cell at the farthest point"},
      {"local_matching", "branch_and_bound_depth", 1, 1, 12,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.local.branch_and_bound_depth};
       },
       "precomputed grids of 1 .. 2^(depth-1) cells for the search"},
      {"local_matching", "precompute_every", 1, 1, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.local.precompute_every};
       },
       "the search's grids are made anew after this many scans (the refinement reads "
       "the "
       "live submap)"},
      {"local_matching", "occupied_space_weight", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.refine.occupied_space_weight, nullptr};
       },
       "least squares: the weight of the grid under the points"},
      {"local_matching", "translation_sigma", 1, 1e-4, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.translation_sigma, nullptr};
       },
       "m; odometry's translation error at rest (motion model)"},
      {"local_matching", "translation_sigma_per_metre", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.translation_sigma_per_metre, nullptr};
       },
       "m per metre driven"},
      {"local_matching", "translation_sigma_per_radian", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.translation_sigma_per_radian, nullptr};
       },
       "m per radian turned"},
      {"local_matching", "rotation_sigma_deg", kRadiansPerDegree, 1e-4, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.rotation_sigma, nullptr};
       },
       "deg; odometry's heading error at rest"},
      {"local_matching", "rotation_sigma_per_radian", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.rotation_sigma_per_radian, nullptr};
       },
       "rad per radian turned"},
      {"local_matching", "imu_rotation_sigma_per_radian", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.imu_rotation_sigma_per_radian, nullptr};
       },
       "rad per radian turned, instead of rotation_sigma_per_radian where the IMU's heading "
       "turns the prediction (mapping.imu_heading)"},
      {"local_matching", "imu_rotation_sigma_per_metre", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.imu_rotation_sigma_per_metre, nullptr};
       },
       "rad per metre driven, instead of rotation_sigma_per_metre there"},
      {"local_matching", "rotation_sigma_per_metre", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.rotation_sigma_per_metre, nullptr};
       },
       "rad per metre driven"},
      {"local_matching", "calibration_window", 1, 0, 100000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.local.calibration_window};
       },
       "scans; odometry's errors against the laser's match over this many recent "
       "scans scale the sigmas above (0: no calibration)"},
      {"local_matching", "calibration_min_scans", 1, 1, 100000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.local.calibration_min_scans};
       },
       "scans; the calibration starts after this many"},
      {"local_matching", "calibration_min_conditioning", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.calibration_min_conditioning, nullptr};
       },
       "only scans whose normals' smaller/larger eigenvalue ratio is at least this "
       "count (they fix their pose)"},
      {"local_matching", "calibration_min_scale", 1, 1e-3, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.calibration_min_scale, nullptr};
       },
       "the calibrated sigmas are at least this times the configured ones"},
      {"local_matching", "calibration_max_scale", 1, 1e-3, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.calibration_max_scale, nullptr};
       },
       "and at most this times"},
      {"local_matching", "motion_penalty", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.motion_penalty, nullptr};
       },
       "correlative score lost per squared sigma away from odometry's prediction"},
      {"local_matching", "prior_weight", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.prior_weight, nullptr};
       },
       "least squares: the pull towards the prediction, per sigma"},
      {"local_matching", "degenerate_conditioning", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.degenerate_conditioning, nullptr};
       },
       "scans whose normals' smaller/larger eigenvalue ratio is below this see one "
       "straight wall"},
      {"local_matching", "degenerate_prior_weight", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.local.degenerate_prior_weight, nullptr};
       },
       "least squares: their pull towards the prediction, per sigma"},
      {"local_matching", "restart_submaps_on_entry", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, nullptr, &o.slam.local.restart_submaps_on_entry};
       },
       "a level entered again starts new submaps at its entry pose"},
      {"local_matching", "min_scans_to_match", 1, 1, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.local.min_scans_to_match};
       },
       "scans are matched against a submap once it holds this many (before: odometry)"},
      {"loop_closure", "max_distance", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.max_distance, nullptr};
       },
       "m; submaps whose centre is further from a scan are not searched"},
      {"loop_closure", "linear_window", 1, 0, 100,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.linear_window, nullptr};
       },
       "m; the branch-and-bound search covers +- this"},
      {"loop_closure", "angular_window_deg", kRadiansPerDegree, 0, 180,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.angular_window, nullptr};
       },
       "deg; and +- this in heading"},
      {"loop_closure", "degenerate_linear_window", 1, 0, 100,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.degenerate_linear_window, nullptr};
       },
       "m; the window of scans that see one straight wall (below "
       "local_matching.degenerate_conditioning), which slide along it"},
      {"loop_closure", "degenerate_angular_window_deg", kRadiansPerDegree, 0, 180,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.degenerate_angular_window, nullptr};
       },
       "deg; and their heading window"},
      {"loop_closure", "angular_step_range", 1, 0.1, 1e9,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.angular_step_range, nullptr};
       },
       "m; the heading step moves a point this far by one cell (nearer points keep it "
       "finer)"},
      {"loop_closure", "max_angular_step_deg", kRadiansPerDegree, 0.01, 10,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.max_angular_step, nullptr};
       },
       "deg; the heading step, also kept below one cell at the farthest point"},
      {"loop_closure", "min_score", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.min_score, nullptr};
       },
       "mean probability under the scan's points for a loop closure (Cartographer: "
       "0.55)"},
      {"loop_closure", "max_correction", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.max_correction, nullptr};
       },
       "m; a loop closure moves a scan at most this plus the drift of both ends since "
       "their last loop closures (0: no limit)"},
      {"loop_closure", "drift_per_metre", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.drift_per_metre, nullptr};
       },
       "m per metre driven since the last loop closure"},
      {"loop_closure", "drift_per_radian", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.drift_per_radian, nullptr};
       },
       "m per radian turned since the last loop closure"},
      {"loop_closure", "max_heading_correction_deg", kRadiansPerDegree, 0, 180,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.max_heading_correction, nullptr};
       },
       "deg; the search covers this plus the heading drift of both ends since their last "
       "loop closures, within its angular window (0: the whole window)"},
      {"loop_closure", "heading_drift_per_metre", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.heading_drift_per_metre, nullptr};
       },
       "rad per metre driven since the last loop closure"},
      {"loop_closure", "heading_drift_per_radian", 1, 0, 1e6,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.heading_drift_per_radian, nullptr};
       },
       "rad per radian turned since the last loop closure"},
      {"loop_closure", "ambiguity_radius", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.ambiguity_radius, nullptr};
       },
       "m; the uniqueness test: a match with another pose further than this that "
       "scores within ambiguity_margin is no loop closure (0: no test)"},
      {"loop_closure", "ambiguity_margin", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.search.ambiguity_margin, nullptr};
       },
       "score; how much worse every pose away from the match must be"},
      {"loop_closure", "branch_and_bound_depth", 1, 1, 12,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.loop.branch_and_bound_depth};
       },
       "precomputed grids of 1 .. 2^(depth-1) cells"},
      {"loop_closure", "sample_every", 1, 1, 100000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.loop.sample_every};
       },
       "one scan in this many is searched against each finished submap"},
      {"loop_closure", "agreement_scans", 1, 0, 1000000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.loop.agreement_scans};
       },
       "scans; a loop closure correcting the graph by more than max_correction is believed "
       "only when another within this many scans agrees with it (0: each believed alone)"},
      {"loop_closure", "agreement_distance", 1, 0, 100,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.agreement_distance, nullptr};
       },
       "m; two such closures agree when the motion between their scans they imply is this near "
       "the graph's"},
      {"loop_closure", "agreement_angle_deg", kRadiansPerDegree, 0, 180,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.agreement_angle, nullptr};
       },
       "deg; and this near in heading"},
      {"loop_closure", "max_closures_per_scan", 1, 0, 1000000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.loop.max_closures_per_scan};
       },
       "a scan with loop closures to this many submaps is searched no further (0: no limit)"},
      {"loop_closure", "max_failed_searches_per_scan", 1, 0, 1000000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.loop.max_failed_searches_per_scan};
       },
       "a scan whose branch-and-bound searches failed this many times is searched no further "
       "(0: no limit)"},
      {"loop_closure", "min_scan_gap", 1, 0, 1000000,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, &o.slam.loop.min_scan_gap};
       },
       "scans; a submap holding a scan nearer than this in the recording is not "
       "searched"},
      {"loop_closure", "quick_accept_margin", 1, -1, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.quick_accept_margin, nullptr};
       },
       "least squares from the estimate first: a score this much above min_score is a "
       "loop "
       "closure without the search (negative: always search)"},
      {"loop_closure", "quick_max_move", 1, 0, 1000,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.quick_max_move, nullptr};
       },
       "m; as long as least squares moved the estimate no further than this"},
      {"loop_closure", "require_free_space", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{nullptr, nullptr, &o.slam.loop.require_free_space};
       },
       "search only submaps that saw the scan's place as free space"},
      {"loop_closure", "min_conditioning", 1, 0, 1,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.loop.min_conditioning, nullptr};
       },
       "scans whose normals' smaller/larger eigenvalue ratio is below this (one "
       "straight wall) "
       "close no loops"},
      {"loop_closure", "occupied_space_weight", 1, 0, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.loop.refine.occupied_space_weight, nullptr}; },
       "least squares refinement of a match"},
      {"loop_closure", "translation_weight", 1, 0, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.loop.refine.translation_weight, nullptr}; },
       ""},
      {"loop_closure", "rotation_weight", 1, 0, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.loop.refine.rotation_weight, nullptr}; },
       ""},
      {"loop_closure", "cache_mb", 1, 1, 100000,
       [](MappingOptions& o) { return detail::SettingRef{&o.slam.loop.cache_mb, nullptr}; },
       "MiB of precomputed grids kept for reuse"},
      {"pose_graph", "optimize_every_n_scans", 1, 1, 100000,
       [](MappingOptions&
              o) { return detail::SettingRef{nullptr, &o.slam.graph.optimize_every_n_scans}; },
       "the graph is optimised after this many new scans"},
      {"pose_graph", "consecutive_translation_sigma", 1, 1e-6, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.graph.consecutive_translation_sigma, nullptr}; },
       "m; local SLAM's motion between two scans"},
      {"pose_graph", "consecutive_rotation_sigma_deg", kRadiansPerDegree, 1e-6, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.graph.consecutive_rotation_sigma, nullptr};
       },
       "deg"},
      {"pose_graph", "submap_translation_sigma", 1, 1e-6, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.graph.submap_translation_sigma, nullptr}; },
       "m; a scan's pose in the submaps it was added to"},
      {"pose_graph", "submap_rotation_sigma_deg", kRadiansPerDegree, 1e-6, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.graph.submap_rotation_sigma, nullptr};
       },
       "deg"},
      {"pose_graph", "loop_translation_sigma", 1, 1e-6, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.graph.loop_translation_sigma, nullptr}; },
       "m; a loop closure's"},
      {"pose_graph", "loop_rotation_sigma_deg", kRadiansPerDegree, 1e-6, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.slam.graph.loop_rotation_sigma, nullptr};
       },
       "deg"},
      {"pose_graph", "huber_scale", 1, 1e-6, 1e6,
       [](MappingOptions& o) { return detail::SettingRef{&o.slam.graph.huber_scale, nullptr}; },
       "sigmas; loop closures further off than this count linearly"},
      {"pose_graph", "loop_outlier_sigmas", 1, 0, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.graph.loop_outlier_sigmas, nullptr}; },
       "sigmas; loop closures left further off after an optimisation are dropped (0: "
       "never)"},
      {"pose_graph", "loop_spread_limit", 1, 0, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.slam.graph.loop_spread_limit, nullptr}; },
       "m; a loop closure's sigma along and across its scan's weakest direction is how far its "
       "match slides that way within ambiguity_margin of its score, up to this (0: "
       "loop_translation_sigma alone)"},
      {"pose_graph", "max_iterations", 1, 1, 100000,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, &o.slam.graph.max_iterations}; },
       "Ceres iterations per optimisation (twice this for the final one)"},
      {"transitions", "pitch_threshold_deg", kRadiansPerDegree, 0, 90,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.transitions.pitch_threshold, nullptr}; },
       "deg; IMU readings with |pitch| above this are between two planes"},
      {"transitions", "join_gap", 1, 0, 100000,
       [](MappingOptions& o) { return detail::SettingRef{&o.transitions.join_gap, nullptr}; },
       "s; excursions closer than this are one transition"},
      {"transitions", "margin", 1, 0, 100000,
       [](MappingOptions& o) { return detail::SettingRef{&o.transitions.margin, nullptr}; },
       "s; a transition starts and ends this much wider"},
      {"levels", "identity_window", 1, 0, 10,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.identity.window, nullptr}; },
       "m; the first scan after a transition is matched against the maps of the levels the "
       "height allows within this, each way (0: height alone decides)"},
      {"levels", "identity_heading_window_deg", 1, 0, 90,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.levels.identity.heading_window_deg, nullptr}; },
       "deg; and within this heading each way"},
      {"levels", "identity_match", 1, 0, 1,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.identity.match, nullptr}; },
       "share of the scan's endpoints on known cells that fall on a level's walls: that level "
       "matches"},
      {"levels", "identity_contradiction", 1, 0, 1,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.levels.identity.contradiction, nullptr}; },
       "at most this share: the layout differs (every candidate so: a new level)"},
      {"levels", "identity_min_known", 1, 0, 1,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.identity.min_known, nullptr}; },
       "share of the scan's endpoints on cells a level's map knows, for either verdict"},
      {"levels", "merge_distance", 1, 0, 1000,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.merge_distance, nullptr}; },
       "m; a level reached again is the nearest known one within max(this, 3 sigma)"},
      {"levels", "dz_sigma", 1, 0, 1000,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.dz_sigma, nullptr}; },
       "m; each transition's height error"},
      {"levels", "dz_sigma_per_metre", 1, 0, 1000,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.dz_sigma_per_metre, nullptr}; },
       "m per metre climbed"},
      {"levels", "translation_sigma_per_frame", 1, 0, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.levels.translation_sigma_per_frame, nullptr}; },
       "m; a re-entered level's first position, per stereo frame of the transition"},
      {"levels", "fallback_sigma_factor", 1, 1, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.levels.fallback_sigma_factor, nullptr}; },
       "that many times wider when IMU and odometry stood in for stereo"},
      {"levels", "visual_yaw_sigma_per_pair_deg", kRadiansPerDegree, 1e-6, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.levels.visual_yaw_sigma_per_pair, nullptr};
       },
       "deg; the stereo chain's turn through a transition, per frame pair"},
      {"levels", "odometry_yaw_sigma_deg", kRadiansPerDegree, 1e-6, 360,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.odometry_yaw_sigma, nullptr}; },
       "deg; odometry's turn through a transition"},
      {"levels", "odometry_yaw_sigma_per_metre_deg", kRadiansPerDegree, 0, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.levels.odometry_yaw_sigma_per_metre, nullptr};
       },
       "deg per metre driven through it"},
      {"levels", "imu_yaw_sigma_deg", kRadiansPerDegree, 0, 360,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.imu_yaw_sigma, nullptr}; },
       "deg; the IMU's heading change through a transition (0: not used)"},
      {"levels", "imu_yaw_window", 1, 0, 100000,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.imu_yaw_window, nullptr}; },
       "s; the IMU's heading at either end is the mean of its readings this near"},
      {"levels", "odometry_agreement", 1, 0, 1000,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.odometry_agreement, nullptr}; },
       "m; a frame pair's stereo motion is used only this near odometry's, in the "
       "plane"},
      {"levels", "odometry_agreement_per_metre", 1, 0, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.levels.odometry_agreement_per_metre, nullptr}; },
       "m per metre driven"},
      {"levels", "vertical_agreement", 1, 0, 1000,
       [](MappingOptions& o) { return detail::SettingRef{&o.levels.vertical_agreement, nullptr}; },
       "m; and this near dead reckoning's climb, or within those it allows"},
      {"visual_odometry", "max_features", 1, 3, 100000,
       [](MappingOptions&
              o) { return detail::SettingRef{nullptr, &o.visual_odometry.max_features}; },
       "goodFeaturesToTrack's corners per frame (the papers: about 200)"},
      {"visual_odometry", "feature_quality", 1, 1e-6, 1,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.feature_quality, nullptr}; },
       "a corner's strength relative to the strongest"},
      {"visual_odometry", "min_feature_distance", 1, 0, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.min_feature_distance, nullptr}; },
       "pixels between corners"},
      {"visual_odometry", "klt_window", 1, 3, 1001,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, &o.visual_odometry.klt_window}; },
       "pixels; calcOpticalFlowPyrLK's window"},
      {"visual_odometry", "klt_levels", 1, 0, 10,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, &o.visual_odometry.klt_levels}; },
       "pyramid levels above the image"},
      {"visual_odometry", "min_disparity", 1, 0, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.min_disparity, nullptr}; },
       "pixels; points with less are too far to trust"},
      {"visual_odometry", "disparity_sigma", 1, 1e-6, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.disparity_sigma, nullptr}; },
       "pixels; the disparity's error"},
      {"visual_odometry", "inlier_pixels", 1, 0.01, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.inlier_pixels, nullptr}; },
       "pixels; a match the motion moves this near where frame b sees it (and its "
       "disparity within 3 disparity_sigma) is an inlier"},
      {"visual_odometry", "max_rotation_error_deg", kRadiansPerDegree, 0, 360,
       [](MappingOptions& o) {
         return detail::SettingRef{&o.visual_odometry.max_rotation_error, nullptr};
       },
       "deg; RANSAC's motions turn this near dead reckoning's prediction"},
      {"visual_odometry", "ransac_iterations", 1, 1, 1000000,
       [](MappingOptions&
              o) { return detail::SettingRef{nullptr, &o.visual_odometry.ransac_iterations}; },
       "RANSAC's triplets"},
      {"visual_odometry", "min_inliers", 1, 3, 100000,
       [](MappingOptions&
              o) { return detail::SettingRef{nullptr, &o.visual_odometry.min_inliers}; },
       "fewer inliers: no stereo motion for the pair"},
      {"visual_odometry", "seed", 1, 0, 2147483647,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, &o.visual_odometry.seed}; },
       "RANSAC's draws, for the same result on every run"},
      {"visual_odometry", "bundle_window", 1, 0, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{nullptr, &o.visual_odometry.bundle_window}; },
       "frames per window of the bundle adjustment (0 or 1: frame pairs only)"},
      {"visual_odometry", "pixel_sigma", 1, 1e-6, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.pixel_sigma, nullptr}; },
       "pixels; a tracked feature's position error in bundle adjustment"},
      {"visual_odometry", "outlier_sigmas", 1, 0.1, 1e6,
       [](MappingOptions&
              o) { return detail::SettingRef{&o.visual_odometry.outlier_sigmas, nullptr}; },
       "sightings further off are dropped and the window solved again"},
      {"visual_odometry", "bundle_iterations", 1, 1, 1000,
       [](MappingOptions&
              o) { return detail::SettingRef{nullptr, &o.visual_odometry.bundle_iterations}; },
       "Ceres iterations per window"},
      {"mapping", "backend", 1, 0, 0,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, nullptr, nullptr, &o.backend}; },
       "the 2D SLAM back end that maps each level", &slam_backend_names()},
      {"mapping", "map_resolution", 1, 0.001, 10,
       [](MappingOptions& o) { return detail::SettingRef{&o.map_resolution, nullptr}; },
       "m per cell of the written maps"},
      {"mapping", "imu_heading", 1, 0, 1,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, nullptr, &o.imu_heading}; },
       "the IMU's heading turns the prediction between scans (odometry keeps the "
       "distances)"},
      {"mapping", "max_map_cells", 1, 1e4, 1e10,
       [](MappingOptions& o) { return detail::SettingRef{&o.slam.max_map_cells, nullptr}; },
       "cells of any one grid (a submap, a level's map); a log that needs more is an error"},
      {"input", "max_line_bytes", 1, 1024, 1 << 30,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, &o.input_max_line_bytes}; },
       "bytes of the longest line of the CARMEN log; a longer line is an error"},
      {"input", "max_readings", 1, 1, 10000000,
       [](MappingOptions& o) { return detail::SettingRef{nullptr, &o.input_max_readings}; },
       "readings (or remissions) of one scan at most; a line with more is skipped"},
  };
  return list;
}

}  // namespace

bool read_mapping_options(const std::filesystem::path& path, MappingOptions* options,
                          DiagnosticList& diagnostics) {
  const std::string file = path.string();
  bool ok = detail::read_settings(path, keys(), options, diagnostics);
  if (ok && options->slam.local.grid.min_probability >= options->slam.local.grid.max_probability) {
    diagnostics.error({file, 0, 0}, "submaps.min_probability must be below max_probability");
    ok = false;
  }
  return ok;
}

std::string format_mapping_options(const MappingOptions& options) {
  return detail::format_settings(
      keys(), options, "# storey map settings (storey map --config FILE); units in each comment\n");
}

bool read_slam_options(const std::filesystem::path& path, Slam2dOptions* options,
                       DiagnosticList& diagnostics) {
  MappingOptions all;
  all.slam = *options;
  if (!read_mapping_options(path, &all, diagnostics)) return false;
  *options = all.slam;
  return true;
}

}  // namespace storey::slam
