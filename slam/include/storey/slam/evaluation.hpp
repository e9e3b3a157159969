// Measuring a SLAM trajectory: the relative-pose metric of Kuemmerle et al. 2009 ("On measuring
// the accuracy of SLAM algorithms") against a relations file, as the SLAM benchmark reports it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"

namespace storey::slam {

// One line of a relations file: the motion from the pose at t1 to the pose at t2, in the frame
// of t1 ("t1 t2 dx dy dz roll pitch yaw", metres and radians; z, roll and pitch are 0 in 2D).
struct Relation {
  double t1 = 0.0, t2 = 0.0;
  Pose2 delta;
};

struct TimedPose {
  double timestamp = 0.0;
  Pose2 pose;
};

bool read_relations(const std::filesystem::path& path, std::vector<Relation>* relations,
                    DiagnosticList& diagnostics);
// A 2D trajectory: lines "timestamp x y theta" (s, m, rad), '#' comments.
bool read_trajectory_2d(const std::filesystem::path& path, std::vector<TimedPose>* trajectory,
                        DiagnosticList& diagnostics);
std::string format_trajectory_2d(const std::vector<TimedPose>& trajectory);
// The odometry pose of every scan of a log: the trajectory of a robot that trusts its wheels.
std::vector<TimedPose> odometry_trajectory(const Dataset& log);

struct RelationErrors {
  std::size_t evaluated = 0;  // relations whose two times are on two different poses
  std::size_t total = 0;      // relations in the file
  double translation_mean = 0, translation_std = 0, translation_median = 0;  // m
  double rotation_mean = 0, rotation_std = 0, rotation_median = 0;           // rad
};

// For each relation whose times both match a pose of the trajectory within `tolerance`
// seconds (and two different poses), the error of the estimated relative motion
// (x1^-1 x2) against the relation's: its translation's length and its rotation's magnitude.
RelationErrors relation_errors(const std::vector<TimedPose>& trajectory,
                               const std::vector<Relation>& relations, double tolerance = 0.011);

}  // namespace storey::slam
