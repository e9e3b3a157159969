#include "storey/slam/scan_matching.hpp"

#include <gtest/gtest.h>

#include "slam_test_util.hpp"

namespace storey::slam {
namespace {

PointCloud points_of(const LaserScan& scan) {
  PointCloud p;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i)
    if (scan.ranges[i] < scan.max_range)
      p.emplace_back(scan.ranges[i] * std::cos(scan.angle(i)),
                     scan.ranges[i] * std::sin(scan.angle(i)));
  return p;
}

ProbabilityGrid grid_of(const std::vector<test::Segment>& room, const Rigid2& at) {
  ProbabilityGrid grid{ProbabilityGridOptions{}};
  const PointCloud p = points_of(test::scan_at(room, at));
  PointCloud hits;
  for (const Eigen::Vector2d& q : p) hits.push_back(at * q);
  for (int i = 0; i < 10; ++i) grid.insert(at.translation(), hits, {});
  return grid;
}

TEST(ProbabilityGrid, HitsBecomeLikelyOccupiedAndRaysLikelyFree) {
  ProbabilityGrid grid{ProbabilityGridOptions{}};
  for (int i = 0; i < 5; ++i) grid.insert({0, 0}, {{2.0, 0.01}}, {{0.01, 1.0}});
  const Eigen::Vector2i hit = grid.cell_of({2.0, 0.01});
  EXPECT_GT(grid.probability(hit.x(), hit.y()), 0.6f);
  const Eigen::Vector2i free = grid.cell_of({1.0, 0.01});
  EXPECT_LT(grid.probability(free.x(), free.y()), 0.46f);
  const Eigen::Vector2i cleared = grid.cell_of({0.01, 0.5});
  EXPECT_LT(grid.probability(cleared.x(), cleared.y()), 0.46f);
  EXPECT_EQ(grid.probability(-100, -100), 0.0f);  // never seen
  // Probabilities stay within the bounds however often a cell is hit.
  for (int i = 0; i < 100; ++i) grid.insert({0, 0}, {{2.0, 0.01}}, {});
  EXPECT_LE(grid.probability(hit.x(), hit.y()), 0.9f + 1e-6f);
}

// A cell's stamp (the scan that last changed it) is 16 bits: past 65535 scans into one grid
// the stamps start again, and every scan still changes the cells it sees, once.
TEST(ProbabilityGrid, ScansPastSixteenBitsOfStampsStillChangeTheirCellsOnce) {
  ProbabilityGrid grid{ProbabilityGridOptions{}};
  for (int i = 0; i < 65533; ++i) grid.insert({0, 0}, {{0.3, 0.01}}, {});
  for (int k = 0; k < 5; ++k) {
    // A hit on a cell never seen, and a second ray through it the same scan.
    const Eigen::Vector2d hit(1.0 + 0.3 * k, 1.0);
    grid.insert({0, 0}, {hit}, {hit * 2.0});
    const Eigen::Vector2i c = grid.cell_of(hit);
    EXPECT_NEAR(grid.probability(c.x(), c.y()), ProbabilityGridOptions{}.hit_probability, 1e-6)
        << "scan " << 65534 + k;
  }
}

TEST(ProbabilityGrid, GrowsToHoldFarScans) {
  ProbabilityGrid grid{ProbabilityGridOptions{}};
  grid.insert({0, 0}, {{1, 1}}, {});
  grid.insert({50, -30}, {{52, -31}}, {});
  const Eigen::Vector2i a = grid.cell_of({1, 1}), b = grid.cell_of({52, -31});
  EXPECT_GT(grid.probability(a.x(), a.y()), 0.5f);
  EXPECT_GT(grid.probability(b.x(), b.y()), 0.5f);
}

TEST(ProbabilityGrid, AFinishedGridKeepsItsProbabilitiesInSixteenBitsAndTakesScansAgain) {
  const auto room = test::test_room();
  ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const ProbabilityGrid before = grid;
  grid.finish();
  grid.finish();  // twice is once
  // Cropped to the known cells, every one within a 16-bit step of what it was.
  EXPECT_EQ(grid.min_cell(), before.known_min());
  EXPECT_EQ(grid.size(), before.known_max() - before.known_min() + Eigen::Vector2i::Ones());
  std::size_t known = 0;
  for (int j = before.min_cell().y(); j < before.min_cell().y() + before.size().y(); ++j)
    for (int i = before.min_cell().x(); i < before.min_cell().x() + before.size().x(); ++i) {
      const float p = before.probability(i, j);
      if (p == 0.0f) {
        EXPECT_EQ(grid.probability(i, j), 0.0f);
        continue;
      }
      ++known;
      EXPECT_NEAR(grid.probability(i, j), p, 1e-5f);
    }
  EXPECT_EQ(known, before.known_cells());
  std::vector<float> row(static_cast<std::size_t>(grid.size().x()));
  grid.copy_row(grid.min_cell().x(), grid.min_cell().y() + 3, grid.size().x(), row.data());
  for (int k = 0; k < grid.size().x(); ++k)
    EXPECT_EQ(row[static_cast<std::size_t>(k)],
              grid.probability(grid.min_cell().x() + k, grid.min_cell().y() + 3));
  // A scan after finish: the grid grows again and the hit counts.
  grid.insert({0, 0}, {{30.0, 0.01}}, {});
  const Eigen::Vector2i far = grid.cell_of({30.0, 0.01});
  EXPECT_GT(grid.probability(far.x(), far.y()), 0.6f);
  const Eigen::Vector2i near = before.known_min();
  EXPECT_NEAR(grid.probability(near.x(), near.y()), before.probability(near.x(), near.y()), 1e-5f);
}

TEST(PrecomputationGrids, LevelsBoundTheCellsTheyCover) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PrecomputationGrids pre(grid, 4);
  ASSERT_EQ(pre.depth(), 4);
  const Eigen::Vector2i size = grid.size();
  for (int y = 0; y < size.y(); y += 7)
    for (int x = 0; x < size.x(); x += 5) {
      int best = 0;
      for (int dy = 0; dy < 8; ++dy)
        for (int dx = 0; dx < 8; ++dx) best = std::max<int>(best, pre.value(0, x + dx, y + dy));
      ASSERT_EQ(pre.value(3, x, y), best) << x << "," << y;
    }
}

// Every value of every level, its margin and beyond included, is the largest of the base
// level's over the 2^h x 2^h cells from it (0 outside the grid): on a room, and on grids
// narrower than the levels' squares, with and without a margin.
TEST(PrecomputationGrids, EveryLevelIsTheMaximumOverItsSquareEverywhere) {
  ProbabilityGrid line{ProbabilityGridOptions{}};
  line.insert({0, 0}, {{0.12, 0.01}}, {});  // a ray of a few cells along x: 1 cell high
  ProbabilityGrid dot{ProbabilityGridOptions{}};
  dot.insert({0, 0}, {}, {});  // the origin's cell alone
  ProbabilityGrid none{ProbabilityGridOptions{}};
  const ProbabilityGrid room = grid_of(test::test_room(), Rigid2(0.3, -0.2, 0.4));
  for (const ProbabilityGrid* grid :
       std::initializer_list<const ProbabilityGrid*>{&room, &line, &dot, &none})
    for (int margin : {0, 3}) {
      const PrecomputationGrids pre(*grid, 5, margin);
      const Eigen::Vector2i size =
          grid->known_cells()
              ? Eigen::Vector2i(grid->known_max() - grid->known_min() + Eigen::Vector2i::Ones())
              : Eigen::Vector2i::Zero();
      int checked = 0, nonzero = 0;
      for (int h = 1; h < pre.depth(); ++h) {
        const int w = 1 << h;
        const int step = size.x() > 40 ? 3 : 1;
        for (int y = -w - margin - 2; y < size.y() + margin + 2; y += step)
          for (int x = -w - margin - 2; x < size.x() + margin + 2; x += step) {
            int best = 0;
            for (int dy = 0; dy < w; ++dy)
              for (int dx = 0; dx < w; ++dx)
                best = std::max<int>(best, pre.value(0, x + dx, y + dy));
            ASSERT_EQ(pre.value(h, x, y), best)
                << "level " << h << " at " << x << "," << y << ", margin " << margin;
            ++checked;
            nonzero += best > 0;
          }
      }
      EXPECT_GT(checked, 100);
      if (grid->known_cells()) {
        EXPECT_GT(nonzero, 0);
      }
    }
}

TEST(CorrelativeScanMatcher, FindsThePoseWithinTheWindow) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PrecomputationGrids pre(grid, 6);
  const Rigid2 truth(0.42, -0.23, 0.12);
  const PointCloud points = points_of(test::scan_at(room, truth));
  CorrelativeSearchOptions o;
  o.linear_window = 0.6;
  o.angular_window = 0.3;
  const auto m = match_correlative(pre, points, Rigid2(0.2, 0.0, 0.0), o);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->pose.x(), truth.x(), 0.05);
  EXPECT_NEAR(m->pose.y(), truth.y(), 0.05);
  EXPECT_NEAR(m->pose.theta(), truth.theta(), 0.01);
  EXPECT_GT(m->score, 0.6);
  // Refinement reaches the pose to well under a cell.
  LeastSquaresMatchOptions lo;
  lo.translation_weight = lo.rotation_weight = 0.1;
  const Rigid2 r = refine_match(grid, points, m->pose, m->pose, lo);
  EXPECT_NEAR(r.x(), truth.x(), 0.01);
  EXPECT_NEAR(r.y(), truth.y(), 0.01);
  EXPECT_NEAR(r.theta(), truth.theta(), 0.003);
  // A threshold above what any pose reaches: no match.
  o.min_score = 0.95;
  EXPECT_FALSE(match_correlative(pre, points, Rigid2(0.2, 0.0, 0.0), o));
}

// The motion penalty ends the window where it exceeds what scores can differ by (0.8 here,
// penalty 0.002 a squared sigma: 20 sigmas): the best pose of the whole window is still found
// when it lies 14 sigmas off, and no pose of the window scores better after its penalty; one
// 30 sigmas off is out of reach, whatever it scores.
TEST(CorrelativeScanMatcher, AMotionPenaltyEndsTheWindowWhereNoPoseCanWin) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PrecomputationGrids pre(grid, 5);
  CorrelativeSearchOptions o;
  o.linear_window = 0.3;
  o.angular_window = 0.35;
  o.motion_penalty = 0.002;
  o.translation_sigma = 0.02;
  o.rotation_sigma = 0.005;
  const auto penalised = [&](const PointCloud& points, const Rigid2& pose) {
    const double d = pose.translation().norm() / o.translation_sigma;
    const double a = pose.theta() / o.rotation_sigma;
    return match_score(grid, points, pose) - o.motion_penalty * (d * d + a * a);
  };
  const Rigid2 near_truth(0.1, 0.0, 0.07);  // 5 and 14 sigmas
  const PointCloud points = points_of(test::scan_at(room, near_truth));
  const auto m = match_correlative(pre, points, Rigid2(), o);
  ASSERT_TRUE(m);  // the penalty pulls it a little towards the centre
  EXPECT_NEAR(m->pose.x(), near_truth.x(), 0.03);
  EXPECT_NEAR(m->pose.theta(), near_truth.theta(), 0.02);
  EXPECT_GT(m->pose.theta(), 0.055);  // 11 sigmas
  // The search's scores are of 8-bit cells: within 0.004 of match_score's.
  EXPECT_GE(m->score, penalised(points, near_truth) - 0.004);
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      for (int k = -7; k <= 7; ++k) {
        const Rigid2 pose(0.05 * i, 0.05 * j, 0.05 * k);
        EXPECT_GE(m->score, penalised(points, pose) - 0.004) << i << " " << j << " " << k;
      }
  // The scan taken 0.15 rad (30 sigmas) off: beyond reach, the match stays near the centre.
  const auto far =
      match_correlative(pre, points_of(test::scan_at(room, Rigid2(0, 0, 0.15))), Rigid2(), o);
  ASSERT_TRUE(far);
  EXPECT_LT(std::abs(far->pose.theta()), 0.11);
  // With sigmas ten times wider it is within reach.
  o.translation_sigma *= 10.0;
  o.rotation_sigma *= 10.0;
  const auto found =
      match_correlative(pre, points_of(test::scan_at(room, Rigid2(0, 0, 0.15))), Rigid2(), o);
  ASSERT_TRUE(found);
  EXPECT_NEAR(found->pose.theta(), 0.15, 0.01);
}

// A corridor 2 m wide and 60 m long, as a submap sees it after scans every 10 cm along 10 m
// of it: two continuous walls (the ends lie beyond the laser's 20 m).
std::vector<test::Segment> corridor() {
  return {{{-30.025, -0.975}, {30.025, -0.975}}, {{-30.025, 1.025}, {30.025, 1.025}}};
}
ProbabilityGrid corridor_grid() {
  ProbabilityGrid grid{ProbabilityGridOptions{}};
  for (int k = -50; k <= 50; ++k) {
    const Rigid2 at(0.1 * k, 0, 0);
    PointCloud hits;
    for (const Eigen::Vector2d& q : points_of(test::scan_at(corridor(), at)))
      hits.push_back(at * q);
    grid.insert(at.translation(), hits, {});
  }
  return grid;
}

TEST(CorrelativeScanMatcher, TheUniquenessTestFlagsACorridorButNotARoom) {
  // A scan from the corridor's middle sees the two walls only, and matches itself shifted
  // along them as well.
  CorrelativeSearchOptions o;
  o.linear_window = 1.0;
  o.angular_window = 0.1;
  o.ambiguity_radius = 0.3;
  o.ambiguity_margin = 0.02;
  {
    const PrecomputationGrids pre(corridor_grid(), 6);
    const auto m =
        match_correlative(pre, points_of(test::scan_at(corridor(), Rigid2(0.1, 0, 0))), {}, o);
    ASSERT_TRUE(m);
    EXPECT_TRUE(m->ambiguous);
    EXPECT_GT(m->second_score, m->score - o.ambiguity_margin);
  }
  {
    const auto room = test::test_room();
    const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
    const PrecomputationGrids pre(grid, 6);
    const Rigid2 truth(0.42, -0.23, 0.05);
    const auto m = match_correlative(pre, points_of(test::scan_at(room, truth)), {}, o);
    ASSERT_TRUE(m);
    EXPECT_FALSE(m->ambiguous);
    EXPECT_NEAR(m->pose.x(), truth.x(), 0.05);
    EXPECT_NEAR(m->pose.y(), truth.y(), 0.05);
  }
}

TEST(MatchSpread, ACorridorsMatchSlidesAlongItButNotAcrossNorARoomsEitherWay) {
  // Two walls and no ends: shifted along them the scan scores the same, out to the limit;
  // across them a cell or two takes its points off the walls.
  {
    const ProbabilityGrid grid = corridor_grid();
    const PointCloud points = points_of(test::scan_at(corridor(), Rigid2(0.1, 0, 0)));
    const Rigid2 at(0.1, 0, 0);
    EXPECT_DOUBLE_EQ(match_spread(grid, points, at, Eigen::Vector2d::UnitX(), 0.02, 2.0), 2.0);
    EXPECT_LE(match_spread(grid, points, at, Eigen::Vector2d::UnitY(), 0.02, 2.0),
              2.0 * grid.resolution());
    // Diagonally the walls' offset grows with the shift's across part.
    const double diagonal =
        match_spread(grid, points, at, Eigen::Vector2d(1.0, 1.0).normalized(), 0.02, 2.0);
    EXPECT_LE(diagonal, 3.0 * grid.resolution());
  }
  // A room's corners fix the scan both ways.
  {
    const auto room = test::test_room();
    const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
    const PointCloud points = points_of(test::scan_at(room, Rigid2(0, 0, 0)));
    const std::vector<Eigen::Vector2d> directions{{1, 0}, {0, 1}};
    for (const Eigen::Vector2d& u : directions)
      EXPECT_LE(match_spread(grid, points, Rigid2(), u, 0.02, 2.0), 2.0 * grid.resolution());
  }
}

TEST(LeastSquaresMatch, AWeakDirectionPriorHoldsOnlyThatDirection) {
  // In the corridor, least squares finds the offset across it from the scan, and the prior
  // along it sets x.
  const ProbabilityGrid grid = corridor_grid();
  const PointCloud points = points_of(test::scan_at(corridor(), Rigid2(0, 0.04, 0)));
  LeastSquaresMatchOptions lo;
  lo.translation_weight = lo.rotation_weight = 0.01;
  lo.weak_direction = Eigen::Vector2d::UnitX();
  lo.weak_direction_weight = 100.0;
  // From x = 0.3, which the walls do not fix, to the target's x = 0; y from the scan.
  const Rigid2 start(0.3, 0.0, 0.0), target(0.0, 0.0, 0.0);
  const Rigid2 r = refine_match(grid, points, start, target, lo);
  EXPECT_NEAR(r.x(), 0.0, 0.01);
  EXPECT_NEAR(r.y(), 0.04, 0.015);
  // Without it, nothing moves x.
  lo.weak_direction_weight = 0.0;
  EXPECT_NEAR(refine_match(grid, points, start, target, lo).x(), 0.3, 0.02);
}

TEST(CorrelativeScanMatcher, BranchAndBoundEqualsExhaustiveSearch) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PointCloud points = points_of(test::scan_at(room, Rigid2(-0.31, 0.17, -0.05)));
  CorrelativeSearchOptions o;
  o.linear_window = 0.4;
  o.angular_window = 0.1;
  const auto fast = match_correlative(PrecomputationGrids(grid, 6), points, Rigid2(), o);
  const auto slow = match_correlative(PrecomputationGrids(grid, 1), points, Rigid2(), o);
  ASSERT_TRUE(fast && slow);
  EXPECT_DOUBLE_EQ(fast->score, slow->score);
  EXPECT_NEAR(fast->pose.x(), slow->pose.x(), 1e-9);
  EXPECT_NEAR(fast->pose.y(), slow->pose.y(), 1e-9);
  EXPECT_NEAR(fast->pose.theta(), slow->pose.theta(), 1e-9);
}

// Grids of depth 3 and more bound groups of neighbouring angles at once, the points the angular
// step was set by apart from the further ones (angular_step_range): the same best match, and
// the same best pose away from it, as the exhaustive search of one level, with and without far
// points, windows small and large.
TEST(CorrelativeScanMatcher, GroupsOfAnglesFindWhatTheExhaustiveSearchFinds) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PrecomputationGrids exhaustive(grid, 1);
  int compared = 0;
  for (const Rigid2& truth :
       {Rigid2(0.27, -0.12, 0.08), Rigid2(-0.35, 0.3, -0.1), Rigid2(0.1, 0.42, 0.15)})
    for (const double step_range : {1e9, 2.0})
      for (const double window : {0.3, 0.8})
        for (const int depth : {3, 5, 6}) {
          CorrelativeSearchOptions o;
          o.linear_window = window;
          o.angular_window = 0.25;
          o.angular_step_range = step_range;
          o.motion_penalty = 0.0;
          o.translation_sigma = 0.2;
          o.rotation_sigma = 0.1;
          // The best pose further than 0.1 m from the match, too, which the bounds of poses
          // far from the best must hold for.
          o.ambiguity_radius = 0.1;
          o.ambiguity_margin = 0.5;
          const PointCloud points = points_of(test::scan_at(room, truth));
          const auto fast =
              match_correlative(PrecomputationGrids(grid, depth), points, Rigid2(), o);
          const auto slow = match_correlative(exhaustive, points, Rigid2(), o);
          ASSERT_TRUE(fast && slow);
          EXPECT_DOUBLE_EQ(fast->score, slow->score) << step_range << " " << window << " " << depth;
          EXPECT_NEAR(fast->pose.x(), slow->pose.x(), 1e-9);
          EXPECT_NEAR(fast->pose.y(), slow->pose.y(), 1e-9);
          EXPECT_NEAR(fast->pose.theta(), slow->pose.theta(), 1e-9);
          EXPECT_EQ(fast->ambiguous, slow->ambiguous);
          EXPECT_DOUBLE_EQ(fast->second_score, slow->second_score)
              << step_range << " " << window << " " << depth;
          ++compared;
        }
  EXPECT_EQ(compared, 36);
}

// The same best score on a grid of isolated posts, where a bound that missed a cell a point can
// reach would miss the match: posts seen from poses turned and moved within the window, near
// (within the step's range) and far.
TEST(CorrelativeScanMatcher, GroupsOfAnglesFindIsolatedPosts) {
  PointCloud posts;
  for (int i = 0; i < 24; ++i) {
    const double a = 0.61 * i, r = i % 3 == 0 ? 7.5 : 1.0 + 0.13 * i;
    posts.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  ProbabilityGrid grid{ProbabilityGridOptions{}};
  for (int i = 0; i < 10; ++i) grid.insert({0, 0}, posts, {});
  const PrecomputationGrids exhaustive(grid, 1);
  int compared = 0;
  for (int k = 0; k < 16; ++k) {
    // Poses spread over the window: offsets to either side and headings between the groups'
    // centres.
    const Rigid2 at(0.05 * ((k * 7) % 11 - 5), 0.05 * ((k * 5) % 9 - 4),
                    0.013 * ((k * 3) % 19 - 9));
    PointCloud seen;
    for (const Eigen::Vector2d& p : posts) seen.push_back(at.inverse() * p);
    for (const int depth : {5, 6}) {
      CorrelativeSearchOptions o;
      o.linear_window = 0.4;
      o.angular_window = 0.15;
      o.angular_step_range = 4.0;
      o.ambiguity_radius = 0.1;
      o.ambiguity_margin = 0.5;
      const auto fast = match_correlative(PrecomputationGrids(grid, depth), seen, Rigid2(), o);
      const auto slow = match_correlative(exhaustive, seen, Rigid2(), o);
      ASSERT_TRUE(fast && slow);
      // Posts make ties: the pose found may be another of the same score, which it must have.
      EXPECT_DOUBLE_EQ(fast->score, slow->score) << k << " " << depth;
      CorrelativeSearchOptions at_pose;
      at_pose.linear_window = 0.0;
      at_pose.angular_window = 0.0;
      at_pose.min_score = -1.0;
      const auto there = match_correlative(exhaustive, seen, fast->pose, at_pose);
      ASSERT_TRUE(there);
      EXPECT_DOUBLE_EQ(there->score, fast->score) << k << " " << depth;
      EXPECT_DOUBLE_EQ(fast->second_score, slow->second_score) << k << " " << depth;
      // With the threshold just below the best, only the bounds of the match's own squares
      // keep it from being pruned.
      o.min_score = slow->score - 1e-9;
      o.ambiguity_radius = 0.0;
      const auto tight = match_correlative(PrecomputationGrids(grid, depth), seen, Rigid2(), o);
      ASSERT_TRUE(tight) << k << " " << depth;
      EXPECT_DOUBLE_EQ(tight->score, slow->score);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 32);
}

// The search reads the grids without a bounds test where all of a candidate's points fall
// inside them, and with one elsewhere: the best score of a scan's near points (all inside) and
// of all its points (some beyond the walls' cells, through the doorway) is the checked mean of
// the cells under them.
TEST(CorrelativeScanMatcher, ScoresAreTheMeanOfTheCellsUnderThePointsInsideTheGridOrNot) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PrecomputationGrids grids(grid, 1);
  const PrecomputationGrids::LevelView l = grids.level(0);
  const PointCloud all = points_of(test::scan_at(room, Rigid2(-0.31, 0.17, -0.05)));
  PointCloud near;
  for (const Eigen::Vector2d& p : all)
    if (p.norm() < 2.0) near.push_back(p);
  std::vector<int> outside;
  for (const PointCloud* points : {static_cast<const PointCloud*>(&near), &all}) {
    CorrelativeSearchOptions o;
    o.linear_window = 0.4;
    o.angular_window = 0.1;
    const auto m = match_correlative(grids, *points, Rigid2(), o);
    ASSERT_TRUE(m);
    double sum = 0.0;
    outside.push_back(0);
    for (const Eigen::Vector2d& p : *points) {
      const Eigen::Vector2d w = m->pose * p;
      const int x = static_cast<int>(std::floor(w.x() / grid.resolution())) - grids.min_cell().x();
      const int y = static_cast<int>(std::floor(w.y() / grid.resolution())) - grids.min_cell().y();
      if (x < 0 || y < 0 || x >= l.width || y >= l.height) ++outside.back();
      sum += grids.value(0, x, y);
    }
    const double expected =
        grids.min_probability() + (grids.max_probability() - grids.min_probability()) * sum /
                                      (255.0 * static_cast<double>(points->size()));
    EXPECT_NEAR(m->score, expected, 1e-12);
  }
  EXPECT_GT(near.size(), 20u);
  EXPECT_EQ(outside[0], 0);
  EXPECT_GT(outside[1], 0);
}

// A margin of zeros around the grids only spares the search its bounds tests: the values, and
// every match (in windows smaller and larger than the margin covers, of points inside the
// grid and beyond it), are those without.
TEST(CorrelativeScanMatcher, AMarginAroundTheGridsChangesNoMatch) {
  const auto room = test::test_room();
  const ProbabilityGrid grid = grid_of(room, Rigid2(0, 0, 0));
  const PrecomputationGrids plain(grid, 5), padded(grid, 5, 24);
  const PrecomputationGrids::LevelView a = plain.level(4), b = padded.level(4);
  EXPECT_EQ(b.margin, 24);
  EXPECT_EQ(b.width, a.width + 48);
  for (int h = 0; h < 5; ++h)
    for (int y = -40; y < grid.size().y() + 40; y += 3)
      for (int x = -40; x < grid.size().x() + 40; x += 3)
        ASSERT_EQ(plain.value(h, x, y), padded.value(h, x, y)) << h << ": " << x << "," << y;
  const PointCloud points = points_of(test::scan_at(room, Rigid2(-0.31, 0.17, -0.05)));
  for (const double window : {0.2, 0.5, 2.0}) {
    CorrelativeSearchOptions o;
    o.linear_window = window;
    o.angular_window = 0.2;
    o.min_score = 0.3;
    o.ambiguity_radius = 0.3;
    o.ambiguity_margin = 0.02;
    for (const Rigid2& start : {Rigid2(), Rigid2(1.5, -2.0, 0.1)}) {
      const auto m = match_correlative(plain, points, start, o);
      const auto n = match_correlative(padded, points, start, o);
      ASSERT_EQ(m.has_value(), n.has_value()) << window;
      if (!m) continue;
      EXPECT_EQ(m->score, n->score) << window;
      EXPECT_EQ(m->ambiguous, n->ambiguous) << window;
      EXPECT_EQ(m->pose.x(), n->pose.x()) << window;
      EXPECT_EQ(m->pose.y(), n->pose.y()) << window;
      EXPECT_EQ(m->pose.theta(), n->pose.theta()) << window;
    }
  }
}

}  // namespace
}  // namespace storey::slam
