#include "storey/slam/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace storey::slam {
namespace {

namespace fs = std::filesystem;

// A square walked at 1 m per second, and its exact relations between consecutive poses.
std::vector<TimedPose> square() {
  std::vector<TimedPose> t;
  const double pi = 3.14159265358979323846;
  for (int i = 0; i < 8; ++i)
    t.push_back(
        {100.0 + i, {double(i % 4 == 1 || i % 4 == 2), double(i % 4 >= 2), (i % 4) * pi / 2}});
  return t;
}

TEST(RelationErrors, AnExactTrajectoryHasNoError) {
  const std::vector<TimedPose> t = square();
  std::vector<Relation> relations;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const Pose2 a = t[i].pose, b = t[i + 1].pose;
    const double c = std::cos(a.theta), s = std::sin(a.theta);
    relations.push_back({t[i].timestamp,
                         t[i + 1].timestamp,
                         {c * (b.x - a.x) + s * (b.y - a.y), -s * (b.x - a.x) + c * (b.y - a.y),
                          std::remainder(b.theta - a.theta, 2 * 3.14159265358979323846)}});
  }
  relations.push_back({50.0, 100.0, {0, 0, 0}});  // a time with no pose: not evaluated
  const RelationErrors e = relation_errors(t, relations);
  EXPECT_EQ(e.total, 8u);
  EXPECT_EQ(e.evaluated, 7u);
  EXPECT_NEAR(e.translation_mean, 0.0, 1e-12);
  EXPECT_NEAR(e.rotation_mean, 0.0, 1e-12);
  // Each estimated step 10 cm too long along x: a 0.1 m error on every relation.
  std::vector<TimedPose> stretched;
  Pose2 pose{0, 0, 0};
  for (std::size_t i = 0; i < t.size(); ++i) {
    stretched.push_back({t[i].timestamp + 0.005, pose});  // within the 11 ms tolerance
    if (i + 1 < t.size()) {
      const Pose2& d = relations[i].delta;
      const double c = std::cos(pose.theta), s = std::sin(pose.theta);
      const double dx = d.x + 0.1;
      pose = {pose.x + c * dx - s * d.y, pose.y + s * dx + c * d.y, pose.theta + d.theta};
    }
  }
  const RelationErrors s = relation_errors(stretched, relations);
  EXPECT_EQ(s.evaluated, 7u);
  EXPECT_NEAR(s.translation_mean, 0.1, 1e-9);
  EXPECT_NEAR(s.translation_median, 0.1, 1e-9);
  EXPECT_NEAR(s.translation_std, 0.0, 1e-9);
  EXPECT_EQ(relation_errors(stretched, relations, 0.001).evaluated, 0u);
}

TEST(MatchRelations, PairsEachTimeWithTheNearestPoseAndSkipsRelationsOnOnePose) {
  // Two poses 10 ms apart (a log printed to 10 ms), then one a second later; unsorted.
  const std::vector<double> timestamps = {10.0, 9.010, 9.0};
  const std::vector<Relation> relations = {
      {9.004, 10.0, {}},   // 9.004 is nearest to 9.0
      {9.006, 9.999, {}},  // and 9.006 to 9.010
      {9.004, 9.006, {}},  // two poses, as above
      {9.0, 9.002, {}},    // both on the pose at 9.0: not evaluated
      {8.0, 9.0, {}},      // 8.0 has no pose within 11 ms
  };
  const std::vector<MatchedRelation> m = match_relations(timestamps, relations);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].relation, 0u);
  EXPECT_EQ(m[0].first, 2u);
  EXPECT_EQ(m[0].second, 0u);
  EXPECT_EQ(m[1].first, 1u);
  EXPECT_EQ(m[1].second, 0u);
  EXPECT_EQ(m[2].relation, 2u);
  EXPECT_EQ(m[2].first, 2u);
  EXPECT_EQ(m[2].second, 1u);
  EXPECT_TRUE(match_relations(timestamps, relations, 0.001).empty());  // 4 ms is too far then
}

TEST(RelationErrors, TheIntelRawOdometryGivesTheBenchmarksFigures) {
  const fs::path data = STOREY_SHARED_DATA;
  if (!fs::exists(data / "relations/intel.relations"))
    GTEST_SKIP() << data << "/relations is missing (../shared/data is needed)";
  std::vector<Relation> relations;
  DiagnosticList d;
  ASSERT_TRUE(read_relations(data / "relations/intel.relations", &relations, d)) << d.to_string();
  EXPECT_EQ(relations.size(), 2984u);
  Dataset log;
  ASSERT_TRUE(read_carmen_log(data / "carmen/intel-raw.clf", &log, d)) << d.to_string();
  const RelationErrors e = relation_errors(odometry_trajectory(log), relations);
  // 119 relations fall on two scans of this log; odometry alone is about 6.5 m off on average.
  EXPECT_EQ(e.evaluated, 119u);
  EXPECT_NEAR(e.translation_mean, 6.50, 0.01);
}

TEST(Trajectory2d, RoundTripsAndReportsBadLines) {
  const fs::path dir = storey::scratch_path("storey_slam_eval");
  fs::create_directories(dir);
  std::string why;
  const std::vector<TimedPose> t = square();
  ASSERT_TRUE(write_file_atomically(dir / "t.txt", format_trajectory_2d(t), &why));
  std::vector<TimedPose> back;
  DiagnosticList d;
  ASSERT_TRUE(read_trajectory_2d(dir / "t.txt", &back, d)) << d.to_string();
  ASSERT_EQ(back.size(), t.size());
  EXPECT_NEAR(back[3].pose.theta, t[3].pose.theta, 1e-6);
  ASSERT_TRUE(write_file_atomically(dir / "bad.relations", "1 2 0 0 0 0 0 0\n3 4 0.5\n", &why));
  std::vector<Relation> relations;
  DiagnosticList bad;
  EXPECT_FALSE(read_relations(dir / "bad.relations", &relations, bad));
  EXPECT_NE(
      bad.to_string().find("bad.relations:2:1: error: expected 't1 t2 dx dy dz roll pitch yaw'"),
      std::string::npos)
      << bad.to_string();
}

// A square of 4 m sides driven in 10 cm steps.
std::vector<Pose2> square_path() {
  std::vector<Pose2> out;
  Pose2 p;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < 40; ++k) {
      out.push_back(p);
      p.x += 0.1 * std::cos(p.theta);
      p.y += 0.1 * std::sin(p.theta);
    }
    p.theta += 3.14159265358979323846 / 2.0;
  }
  return out;
}

TEST(PlanarRpe, AnExactTrajectoryHasNoErrorAndEveryPoseAMetreFromTheEndIsPaired) {
  const std::vector<Pose2> truth = square_path();
  const PlanarRpe e = planar_rpe(truth, truth, 1.0);
  // 160 poses; the last ten (less than 1 m from the end) have no partner.
  EXPECT_EQ(e.pairs, 150u);
  EXPECT_NEAR(e.translation_rmse, 0.0, 1e-12);
  EXPECT_NEAR(e.rotation_rmse, 0.0, 1e-12);
}

TEST(PlanarRpe, ATooLongStepAndAHeadingDriftShowAsTheirErrorPerMetre) {
  // 10 m straight on in 10 cm steps.
  std::vector<Pose2> truth;
  for (int i = 0; i <= 100; ++i) truth.push_back({0.1 * i, 0.0, 0.0});
  // Odometry that reads each 10 cm as 10.2 cm: 2 cm per metre.
  std::vector<Pose2> estimate = truth;
  for (Pose2& p : estimate) p.x *= 1.02;
  PlanarRpe e = planar_rpe(estimate, truth, 1.0);
  EXPECT_EQ(e.pairs, 91u);
  EXPECT_NEAR(e.translation_rmse, 0.02, 1e-9);
  EXPECT_NEAR(e.rotation_rmse, 0.0, 1e-12);
  // The whole path turned and moved (another map frame): no relative error.
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double c = std::cos(0.3), s = std::sin(0.3);
    estimate[i] = {c * truth[i].x + 2.0, s * truth[i].x - 1.0, truth[i].theta + 0.3};
  }
  e = planar_rpe(estimate, truth, 1.0);
  EXPECT_NEAR(e.translation_rmse, 0.0, 1e-9);
  EXPECT_NEAR(e.rotation_rmse, 0.0, 1e-9);
  // A heading that drifts 0.01 rad a step, positions right: 0.1 rad per metre.
  for (std::size_t i = 0; i < truth.size(); ++i)
    estimate[i] = {truth[i].x, truth[i].y, 0.01 * static_cast<double>(i)};
  e = planar_rpe(estimate, truth, 1.0);
  EXPECT_NEAR(e.rotation_rmse, 0.1, 1e-9);
}

TEST(PlanarRpe, PosesOfTwoVisitsAreNotPairedAcross) {
  std::vector<Pose2> truth = square_path();
  std::vector<std::size_t> visit(truth.size(), 0);
  // The second half is a later visit, its estimate shifted by 5 m (another pass, another
  // drift): pairs across the cut would carry the shift.
  std::vector<Pose2> estimate = truth;
  for (std::size_t i = 80; i < truth.size(); ++i) {
    visit[i] = 1;
    estimate[i].x += 5.0;
  }
  const PlanarRpe cut = planar_rpe(estimate, truth, 1.0, visit);
  EXPECT_EQ(cut.pairs, 140u);  // ten poses at the end of each visit have no partner
  EXPECT_NEAR(cut.translation_rmse, 0.0, 1e-9);
  EXPECT_GT(planar_rpe(estimate, truth, 1.0).translation_rmse, 1.0);
}

}  // namespace
}  // namespace storey::slam
