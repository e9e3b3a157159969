#include "storey/semantics/ground_classifier.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "scratch_path.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/scene.hpp"

namespace storey::semantics {
namespace {

script::Scene load(const std::string& text) {
  DiagnosticList diagnostics;
  std::optional<script::Scene> scene =
      script::load_scene_from_string(text, "world.scene", {}, diagnostics);
  EXPECT_TRUE(scene) << diagnostics.to_string();
  return scene ? *scene : script::Scene{};
}

// Six risers up along +x from x = 5, and a ramp up along +y from y = 10 at x = 20.
const char* kWorld = R"(add level low z=0
add level high z=1
add stairs flight level=low to=high at=(5, 0) yaw=0 count=6 tread=0.3 width=1.2
add ramp slope level=low to=high at=(20, 10) yaw=90 width=1.5
)";

Pose3 pose(double x, double y, double yaw_deg) {
  Pose3 p;
  p.x = x;
  p.y = y;
  p.yaw = yaw_deg * kPi / 180.0;
  return p;
}

TEST(TruthGroundClass, TheFlightAheadGivesItsKindAndTheRobotsWayOnIt) {
  const script::Scene world = load(kWorld);
  const GroundLabelOptions o;
  EXPECT_EQ(truth_ground_class(world, pose(4.0, 0.0, 0), o), GroundClass::kStairsUp);
  // From the top (the flight is 1.8 m long), looking back down it.
  EXPECT_EQ(truth_ground_class(world, pose(7.5, 0.0, 180), o), GroundClass::kStairsDown);
  EXPECT_EQ(truth_ground_class(world, pose(20.0, 9.0, 90), o), GroundClass::kRampUp);
  EXPECT_EQ(truth_ground_class(world, pose(20.0, 23.5, -90), o), GroundClass::kRampDown);
  // Far from both, and facing away.
  EXPECT_EQ(truth_ground_class(world, pose(0.0, 0.0, 0), o), GroundClass::kFlat);
  EXPECT_EQ(truth_ground_class(world, pose(4.0, 0.0, 180), o), GroundClass::kFlat);
  // Looking across the flight: no one class is right.
  EXPECT_EQ(truth_ground_class(world, pose(5.9, -1.5, 90), o), std::nullopt);
}

TEST(GroundFeatures, HolesAreInterpolatedAndMarked) {
  GroundProfile p;
  const double nan = std::nan("");
  p.height = {0.0, nan, 0.2, nan};
  p.spread = {0.0, nan, 0.01, nan};
  p.distance = {0.45, 0.55, 0.65, 0.75};
  p.points = {20, 0, 20, 0};
  const std::vector<float> f = ground_features(p, {0.0, 0.1});
  ASSERT_EQ(f.size(), 14u);
  EXPECT_NEAR(f[1], 0.5, 1e-6);   // halfway between 0 and 0.2 m, in units of 0.2 m
  EXPECT_NEAR(f[3], 1.0, 1e-6);   // held at the last seen bin
  EXPECT_EQ(f[4 + 1], 0.0f);      // not seen
  EXPECT_EQ(f[4 + 2], 1.0f);      // seen
  EXPECT_NEAR(f[13], 0.0, 1e-6);  // roll
  EXPECT_NEAR(f[12], 0.1 / (kPi / 180.0) / 20.0, 1e-5);
}

// Three separable classes of made-up features: the network learns them, and a model read back
// from its text gives the same probabilities.
TEST(GroundClassifier, LearnsSeparableClassesAndReadsBackWhatItWrites) {
  const GroundProfileOptions profile;  // 26 bins: 80 features
  std::vector<std::vector<float>> features;
  std::vector<GroundClass> labels;
  for (int i = 0; i < 300; ++i) {
    const int c = i % 3;
    std::vector<float> f(80, 0.0f);
    for (int b = 0; b < 26; ++b) {
      const double d = 0.45 + 0.1 * b;
      f[static_cast<std::size_t>(b)] =
          static_cast<float>(c == 1   ? (d > 1.5 ? 0.8 * std::floor((d - 1.5) / 0.3 + 1) : 0.0)
                             : c == 2 ? (d > 1.5 ? 0.5 * (d - 1.5) : 0.0)
                                      : 0.0) +
          0.02f * static_cast<float>((i * 7 + b * 13) % 11 - 5);
      f[static_cast<std::size_t>(26 + b)] = 1.0f;
    }
    features.push_back(f);
    labels.push_back(c == 0   ? GroundClass::kFlat
                     : c == 1 ? GroundClass::kStairsUp
                              : GroundClass::kRampUp);
  }
  GroundTrainingOptions o;
  o.hidden = {8};
  o.iterations = 200;
  const GroundClassifier model = GroundClassifier::train(features, labels, profile, o);
  int right = 0;
  for (std::size_t i = 0; i < features.size(); ++i)
    right += most_likely(model.classify(features[i])) == labels[i];
  EXPECT_GE(right, 285);  // 95 %

  DiagnosticList d;
  const std::optional<GroundClassifier> back =
      GroundClassifier::from_text(model.to_text(), "model.yml", d);
  ASSERT_TRUE(back) << d.to_string();
  for (std::size_t i = 0; i < 10; ++i) {
    const GroundProbabilities a = model.classify(features[i]), b = back->classify(features[i]);
    for (int k = 0; k < kGroundClassCount; ++k)
      EXPECT_NEAR(a[static_cast<std::size_t>(k)], b[static_cast<std::size_t>(k)], 1e-6);
  }
  // Training again on the same data gives the same model, to the byte.
  EXPECT_EQ(GroundClassifier::train(features, labels, profile, o).to_text(), model.to_text());
}

TEST(GroundClassifier, AFileThatIsNoModelIsAnError) {
  DiagnosticList d;
  EXPECT_FALSE(GroundClassifier::from_text("%YAML:1.0\nsomething: 1\n", "m.yml", d));
  EXPECT_EQ(d.to_string(),
            "m.yml: error: not a ground classifier (no storey_ground_classifier node)\n");
  EXPECT_FALSE(d.has_io_errors());
  // Garbage that OpenCV cannot parse: our words, not OpenCV's exception text.
  DiagnosticList garbage;
  EXPECT_FALSE(
      GroundClassifier::from_text(std::string("\x7f\x45LF\0\1{[: ,", 11), "g.yml", garbage));
  EXPECT_EQ(garbage.to_string(),
            "g.yml: error: not a ground classifier (OpenCV cannot read it as a YAML model)\n");
  // The built-in model with its bin made tiny (10^12 bins) or its network cut off.
  const std::string builtin = GroundClassifier::builtin().to_text();
  std::string tiny = builtin;
  const std::size_t bin = tiny.find("   bin: ");
  ASSERT_NE(bin, std::string::npos);
  tiny.replace(bin, tiny.find('\n', bin) - bin, "   bin: 1.0e-12");
  DiagnosticList small;
  EXPECT_FALSE(GroundClassifier::from_text(tiny, "t.yml", small));
  EXPECT_EQ(small.to_string(),
            "t.yml: error: not a ground classifier (bin must be a number in 0.001 .. 10)\n");
  DiagnosticList cut;
  EXPECT_FALSE(GroundClassifier::from_text(builtin.substr(0, builtin.size() / 2), "c.yml", cut));
  EXPECT_NE(cut.to_string().find("c.yml: error: not a ground classifier ("), std::string::npos)
      << cut.to_string();
  DiagnosticList missing;
  EXPECT_FALSE(GroundClassifier::read("/nonexistent/model.yml", missing));
  EXPECT_NE(missing.to_string().find("/nonexistent/model.yml: error: "), std::string::npos);
  EXPECT_TRUE(missing.has_io_errors());
}

TEST(GroundFrames, ADisparityImageIsCheckedAndNamed) {
  const std::filesystem::path dir = storey::scratch_path("storey_disparity");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  CameraCalibration camera;
  camera.width = 4;
  camera.height = 3;
  ASSERT_TRUE(cv::imwrite((dir / "good.png").string(), cv::Mat(3, 4, CV_16U, cv::Scalar(512))));
  ASSERT_TRUE(cv::imwrite((dir / "wide.png").string(), cv::Mat(3, 5, CV_16U, cv::Scalar(512))));
  ASSERT_TRUE(cv::imwrite((dir / "eight.png").string(), cv::Mat(3, 4, CV_8U, cv::Scalar(2))));
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "text.png", "not an image", &why));
  cv::Mat out;
  DiagnosticList d;
  EXPECT_TRUE(read_disparity(dir / "good.png", camera, &out, d)) << d.to_string();
  EXPECT_EQ(out.at<std::uint16_t>(2, 3), 512);
  for (const char* name : {"wide.png", "eight.png", "text.png", "missing.png"})
    EXPECT_FALSE(read_disparity(dir / name, camera, &out, d)) << name;
  const std::string text = d.to_string();
  EXPECT_NE(text.find("wide.png: error: the disparity image is 5 x 3 pixels, the calibration's "
                      "camera 4 x 3"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("eight.png: error: not a 16-bit disparity PNG"), std::string::npos) << text;
  EXPECT_NE(text.find("text.png: error: not a 16-bit disparity PNG"), std::string::npos) << text;
  EXPECT_NE(text.find("missing.png: error: cannot open"), std::string::npos) << text;
  std::filesystem::remove_all(dir);
}

TEST(GroundClassifier, TheBuiltInModelLoadsAndReadsItsProfile) {
  const GroundClassifier& model = GroundClassifier::builtin();
  EXPECT_GT(model.profile_options().max_distance, model.profile_options().min_distance);
  const std::size_t inputs = 3 * (profile_bin_edges(model.profile_options()).size() - 1) + 2;
  const std::vector<float> flat(inputs, 0.0f);
  const GroundProbabilities p = model.classify(flat);
  double sum = 0.0;
  for (double x : p) sum += x;
  EXPECT_NEAR(sum, 1.0, 1e-9);
}

GroundProbabilities certain(GroundClass c, double p = 0.9) {
  GroundProbabilities out;
  out.fill((1.0 - p) / (kGroundClassCount - 1));
  out[static_cast<std::size_t>(c)] = p;
  return out;
}

TEST(FuseGroundClasses, AOneFrameBlipIsSmoothedAway) {
  std::vector<GroundFrame> frames;
  for (int i = 0; i < 20; ++i)
    frames.push_back({i * 0.25, certain(i == 5    ? GroundClass::kRampUp
                                        : i >= 12 ? GroundClass::kStairsUp
                                                  : GroundClass::kFlat,
                                        0.7)});
  const std::vector<GroundClass> fused = fuse_ground_classes(frames, {}, {}, {});
  ASSERT_EQ(fused.size(), frames.size());
  EXPECT_EQ(fused[5], GroundClass::kFlat);
  EXPECT_EQ(fused[11], GroundClass::kFlat);
  EXPECT_EQ(fused[12], GroundClass::kStairsUp);
  EXPECT_EQ(fused[19], GroundClass::kStairsUp);
}

// The robot sees a ramp, drives 3 m on over it and stays level: the IMU says there was none.
// When it climbs on the way, the climb and its pitch say what it was.
TEST(FuseGroundClasses, TheImuDropsAFlightTheRobotDroveOverLevel) {
  std::vector<GroundFrame> frames;
  std::vector<ImuReading> imu;
  std::vector<OdometryReading> odometry;
  for (int i = 0; i < 60; ++i) {
    const double t = i * 0.25;
    frames.push_back({t, certain(i >= 4 && i < 10 ? GroundClass::kRampUp : GroundClass::kFlat)});
    OdometryReading o;
    o.timestamp = t;
    o.pose.x = 0.3 * t;
    odometry.push_back(o);
    ImuReading r;
    r.timestamp = t;
    imu.push_back(r);
  }
  std::vector<GroundClass> fused = fuse_ground_classes(frames, imu, odometry, {});
  for (GroundClass c : fused) EXPECT_EQ(c, GroundClass::kFlat);
  // A threshold's jolt, nose up then down, climbs nothing: still flat.
  for (ImuReading& r : imu)
    if (r.timestamp > 4.0 && r.timestamp < 5.0)
      r.pitch = (r.timestamp < 4.5 ? -6.0 : 6.0) * kPi / 180.0;
  fused = fuse_ground_classes(frames, imu, odometry, {});
  for (GroundClass c : fused) EXPECT_EQ(c, GroundClass::kFlat);
  for (ImuReading& r : imu)
    if (r.timestamp > 4.0 && r.timestamp < 7.0) r.pitch = -5.0 * kPi / 180.0;
  fused = fuse_ground_classes(frames, imu, odometry, {});
  EXPECT_EQ(fused[6], GroundClass::kRampUp);
  // Tilted 28 deg nose down on it: what the network took for a ramp up was stairs going down.
  for (ImuReading& r : imu)
    if (r.timestamp > 4.0 && r.timestamp < 7.0) r.pitch = 28.0 * kPi / 180.0;
  fused = fuse_ground_classes(frames, imu, odometry, {});
  EXPECT_EQ(fused[6], GroundClass::kStairsDown);
}

// The robot drives at 0.3 m/s over a 5 deg ramp from x = 4 to 7 m. The network sees it only
// from x = 3.2 m (the labels' rule says from about 1.9 m: a quarter of the points 0.7 to 2.5 m
// ahead on it) and stops at 5 m. The IMU says where the robot drove on it, and the frames about
// it are labelled by what they looked at.
TEST(FuseGroundClasses, TheImuPlacesARampTheNetworkSawLate) {
  const double speed = 0.3;
  std::vector<GroundFrame> frames;
  std::vector<ImuReading> imu;
  std::vector<OdometryReading> odometry;
  for (int i = 0; i < 40 * 20; ++i) {
    const double t = i * 0.05, x = speed * t;
    OdometryReading o;
    o.timestamp = t;
    o.pose.x = x;
    odometry.push_back(o);
    ImuReading r;
    r.timestamp = t;
    r.pitch = (x >= 4.0 && x <= 7.0 ? -5.0 : 0.3) * kPi / 180.0;  // a 0.3 deg bias off it
    imu.push_back(r);
    if (i % 5 == 0)
      frames.push_back(
          {t, certain(x >= 3.2 && x < 5.0 ? GroundClass::kRampUp : GroundClass::kFlat)});
  }
  const auto frame_at = [&](double x) { return static_cast<std::size_t>(x / speed * 4.0 + 0.5); };
  GroundFusionOptions unplaced;
  unplaced.place = false;
  std::vector<GroundClass> fused = fuse_ground_classes(frames, imu, odometry, unplaced);
  EXPECT_EQ(fused[frame_at(2.4)], GroundClass::kFlat);
  EXPECT_EQ(fused[frame_at(3.5)], GroundClass::kRampUp);
  EXPECT_EQ(fused[frame_at(5.5)], GroundClass::kFlat);

  std::vector<GroundCrossing> crossings;
  fused = fuse_ground_classes(frames, imu, odometry, {}, &crossings);
  ASSERT_EQ(crossings.size(), 1u);
  EXPECT_EQ(crossings[0].ground, GroundClass::kRampUp);
  EXPECT_NEAR(speed * crossings[0].on, 4.0, 0.1);
  EXPECT_NEAR(speed * crossings[0].off, 7.0, 0.1);
  EXPECT_EQ(fused[frame_at(1.6)], GroundClass::kFlat);
  EXPECT_EQ(fused[frame_at(2.4)], GroundClass::kRampUp);
  EXPECT_EQ(fused[frame_at(5.5)], GroundClass::kRampUp);
  EXPECT_EQ(fused[frame_at(6.3)], GroundClass::kFlat);
  EXPECT_EQ(fused[frame_at(9.0)], GroundClass::kFlat);
}

TEST(ConfusionMatrix, CountsAndAccuracy) {
  ConfusionMatrix m;
  m.add(GroundClass::kFlat, GroundClass::kFlat);
  m.add(GroundClass::kFlat, GroundClass::kFlat);
  m.add(GroundClass::kStairsUp, GroundClass::kFlat);
  m.add(GroundClass::kRampDown, GroundClass::kRampDown);
  EXPECT_EQ(m.total(), 4u);
  EXPECT_EQ(m.correct(), 3u);
  EXPECT_DOUBLE_EQ(m.accuracy(), 0.75);
  const std::string text = m.to_text();
  EXPECT_NE(text.find("stairs up"), std::string::npos);
  EXPECT_NE(text.find("accuracy 75.0% of 4 frames"), std::string::npos) << text;
}

}  // namespace
}  // namespace storey::semantics
