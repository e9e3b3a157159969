// Measuring a SLAM trajectory: the relative-pose metric of Kuemmerle et al. 2009 ("On measuring
// the accuracy of SLAM algorithms") against a relations file, as the SLAM benchmark reports it.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/trajectory.hpp"

namespace storey::slam {

// One line of a relations file: the motion from the pose at t1 to the pose at t2, in the frame
// of t1 ("t1 t2 dx dy dz roll pitch yaw", metres and radians; z, roll and pitch are 0 in 2D).
struct Relation {
  double t1 = 0.0, t2 = 0.0;
  Pose2 delta;
};

bool read_relations(const std::filesystem::path& path, std::vector<Relation>* relations,
                    DiagnosticList& diagnostics);
// The odometry pose of every scan of a log: the trajectory of a robot that trusts its wheels.
std::vector<TimedPose> odometry_trajectory(const Dataset& log);

struct RelationErrors {
  std::size_t evaluated = 0;  // relations whose two times are on two different poses
  std::size_t total = 0;      // relations in the file
  double translation_mean = 0, translation_std = 0, translation_median = 0;  // m
  double rotation_mean = 0, rotation_std = 0, rotation_median = 0;           // rad
};

// The relations whose times both match a pose of the trajectory (the nearest in time, within
// `tolerance` seconds), and two different poses: the relation's index and the two poses'.
struct MatchedRelation {
  std::size_t relation = 0, first = 0, second = 0;
};
std::vector<MatchedRelation> match_relations(const std::vector<double>& timestamps,
                                             const std::vector<Relation>& relations,
                                             double tolerance = 0.011);

// For each relation match_relations pairs with the trajectory, the error of the estimated relative
// motion (x1^-1 x2) against the relation's: its translation's length and its rotation's magnitude.
RelationErrors relation_errors(const std::vector<TimedPose>& trajectory,
                               const std::vector<Relation>& relations, double tolerance = 0.011);

// The absolute trajectory error (Sturm et al. 2012) of positions paired by index, after the
// rigid motion in the plane that fits them best.
struct PlanarAte {
  double rmse = 0.0, max = 0.0;  // m
};
PlanarAte planar_ate(const std::vector<Eigen::Vector2d>& estimate,
                     const std::vector<Eigen::Vector2d>& truth);

// The relative pose error (Sturm et al. 2012's RPE) over `delta` metres of the true path: for
// each pose, the first later one at least that far along the truth, and the error of the
// estimated motion between the two (in the first's frame) against the true motion. Poses are
// paired by index, `segment` (same size; may be empty) cuts them into runs that are not
// paired across (visits of a level).
struct PlanarRpe {
  std::size_t pairs = 0;
  double translation_rmse = 0.0;  // m
  double rotation_rmse = 0.0;     // rad
};
PlanarRpe planar_rpe(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth,
                     double delta, const std::vector<std::size_t>& segment = {});

// A trajectory against reference poses (a pose file, a SLAM-corrected log's poses): each pose
// paired with the reference pose nearest in time (within `tolerance` seconds) where both have a
// clock (timestamp_clock), otherwise by index where both have as many poses; then the ATE and
// the RPE over 1 m of the pairs. `problem` says why nothing could be paired.
struct PoseFileErrors {
  std::size_t paired = 0;
  bool by_index = false;
  PlanarAte ate;
  PlanarRpe rpe;
  std::string problem;
};
PoseFileErrors pose_file_errors(const std::vector<TimedPose>& estimate,
                                const std::vector<TimedPose>& reference, double tolerance = 0.011);

// Against a simulated run's truth: per level found, the truth level most of its scans were on,
// its absolute trajectory error after the best rigid fit in the plane (Sturm et al. 2012's
// ATE), its relative pose error over 1 m, and its height error against the median truth height of
// those scans (relative to the first level, as the map's heights are).
struct LevelError {
  std::string id, truth_level;
  std::size_t poses = 0;
  double ate_rmse = 0.0, ate_max = 0.0;  // m
  PlanarRpe rpe;                         // over 1 m of the true path, within each visit
  double z_error = 0.0;                  // m
};
struct TruthErrors {
  std::size_t levels = 0, truth_levels = 0;
  std::vector<LevelError> per_level;
};
TruthErrors truth_errors(const MultiLevelMap& map, const std::vector<TruthSample>& truth);

}  // namespace storey::slam
