#include "storey/sim/ground_worlds.hpp"

#include <gtest/gtest.h>

#include "storey/script/scene.hpp"

namespace storey::sim {
namespace {

TEST(GroundWorld, OddSeedsAreStairsEvenOnesRampsAndEachSeedIsOneWorld) {
  for (unsigned long long seed : {1ull, 2ull, 7ull, 1000ull}) {
    const GroundWorld a = make_ground_world(seed), b = make_ground_world(seed);
    EXPECT_EQ(a.element, seed % 2 == 1 ? "stairs" : "ramp") << seed;
    EXPECT_EQ(a.script, b.script) << seed;
    EXPECT_EQ(a.options.robot.speed, b.options.robot.speed) << seed;
  }
  EXPECT_NE(make_ground_world(3).script, make_ground_world(5).script);
}

TEST(GroundWorld, TheScriptLoadsWithItsLevelsFlightAndPath) {
  for (unsigned long long seed = 1; seed <= 12; ++seed) {
    const GroundWorld w = make_ground_world(seed);
    DiagnosticList d;
    const std::optional<script::Scene> scene =
        script::load_scene_from_string(w.script, "world.scene", {}, d);
    ASSERT_TRUE(scene) << seed << "\n" << d.to_string();
    EXPECT_FALSE(d.has_errors()) << d.to_string();
    const script::Element* flight = scene->find("flight");
    ASSERT_NE(flight, nullptr) << seed;
    EXPECT_EQ(flight->kind(), w.element);
    ASSERT_NE(scene->find("drive"), nullptr) << seed;
    EXPECT_EQ(scene->find("drive")->kind(), "path");
    ASSERT_NE(scene->find("high"), nullptr);
    // The high level is what the flight climbs: 0.25 to 1.62 m (9 risers of 18 cm at most).
    const double z = scene->find("high")->value("z")->number;
    EXPECT_GT(z, 0.2) << seed;
    EXPECT_LT(z, 1.7) << seed;
    // The sensors' noise is drawn within its ranges.
    EXPECT_GE(w.options.robot.speed, 0.25);
    EXPECT_LE(w.options.robot.speed, 0.4);
    EXPECT_DOUBLE_EQ(w.options.stereo.rate, 4.0);
  }
}

}  // namespace
}  // namespace storey::sim
