// The stairs and ramps classifier (paper 004, section 5): a small neural network (OpenCV's
// ml::ANN_MLP) that reads the levelled ground profile in front of the robot from one stereo
// frame and says which of five kinds of ground it is. Then the frames of a run are fused
// (a hidden Markov model over the classes, solved by Viterbi), and the IMU filters the false
// positives: ground the robot then drove over without tilting was flat, and ground it tilted on
// was stairs or a ramp by how steeply.
//
// The trained model is part of the library (semantics/models/ground_classifier.yml, made by
// `storey train ground-classifier`); `read` takes another one.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/ground_profile.hpp"

namespace storey::semantics {

enum class GroundClass { kFlat = 0, kStairsUp, kStairsDown, kRampUp, kRampDown };
inline constexpr int kGroundClassCount = 5;
using GroundProbabilities = std::array<double, kGroundClassCount>;

// "flat", "stairs up", "stairs down", "ramp up", "ramp down".
std::string_view ground_class_name(GroundClass c);
bool is_stairs(GroundClass c);
bool is_ramp(GroundClass c);

// The profile the classifier is trained on: ground_profile's, and coarse bins out to 7 m.
GroundProfileOptions classifier_profile_options();

// The network's input for one frame: each bin's height (missing ones interpolated), whether it
// was seen, its spread, and the robot's tilt.
std::vector<float> ground_features(const GroundProfile& profile, Tilt tilt);

// What the ground ahead of a robot at `robot` (the truth pose) is in a world: points along its
// heading from `near` to `far` that fall on a flight of stairs or a ramp; `share` of them or
// more make it that element, up or down by the robot's direction on it. nullopt where the robot
// looks across the element (more than `max_angle_deg` off its axis): no one class is right.
struct GroundLabelOptions {
  double near = 0.7, far = 2.5, step = 0.1;  // m
  double share = 0.25;
  double max_angle_deg = 45.0;
};
std::optional<GroundClass> truth_ground_class(const script::Scene& world, const Pose3& robot,
                                              const GroundLabelOptions& options);

struct GroundTrainingOptions {
  std::vector<int> hidden = {48};  // neurons per hidden layer
  int iterations = 2000;
  double epsilon = 1e-6;
  int balance = 3;  // classes are repeated up to this many times towards the largest one's size
};

class GroundClassifier {
 public:
  // The model built into the library.
  static const GroundClassifier& builtin();
  // A model file written by `write` (YAML); nullopt with an error at the file (Cause::kIo when
  // it cannot be read). `source` names the text in from_text's errors.
  static std::optional<GroundClassifier> read(const std::filesystem::path& path,
                                              DiagnosticList& diagnostics);
  static std::optional<GroundClassifier> from_text(const std::string& text,
                                                   const std::string& source,
                                                   DiagnosticList& diagnostics);
  // Trains a network on frames' features and labels (deterministic).
  static GroundClassifier train(const std::vector<std::vector<float>>& features,
                                const std::vector<GroundClass>& labels,
                                const GroundProfileOptions& profile,
                                const GroundTrainingOptions& options);

  std::string to_text() const;
  bool write(const std::filesystem::path& path, DiagnosticList& diagnostics) const;

  // The classes' probabilities for one frame's features (a softmax of the network's outputs).
  GroundProbabilities classify(const std::vector<float>& features) const;
  // One frame from its disparity image and the IMU's tilt.
  GroundProbabilities classify(const cv::Mat& disparity, const CameraCalibration& camera,
                               Tilt tilt) const;
  // The profile the model was trained on.
  const GroundProfileOptions& profile_options() const { return profile_; }

 private:
  struct Net;
  std::shared_ptr<const Net> net_;
  GroundProfileOptions profile_;
};

GroundClass most_likely(const GroundProbabilities& p);

// The IMU's roll and pitch nearest `timestamp` (zero without readings).
Tilt tilt_at(const std::vector<ImuReading>& imu, double timestamp);

// One classified frame of a run.
struct GroundFrame {
  double timestamp = 0.0;
  GroundProbabilities probabilities{};
};

struct GroundFusionOptions {
  double stay = 0.93;  // the model's probability that a frame keeps the class of the one before
  // The IMU check: once the robot has driven `check_distance` ahead of a detection, turning less
  // than `max_turn_deg`, what it climbed from the detection's first frame on says what the
  // detection was. Less than `min_climb` up or down: a false positive, flat (a bump jolts the
  // pitch, but climbs nothing). Else its steepest pitch held for `hold`: `stairs_pitch_deg` or
  // more is stairs (a tracked robot on their nosings pitches 20 to 35 deg), less a ramp; a
  // climb up, up.
  double check_distance = 2.5;  // m
  double max_turn_deg = 45.0;
  double min_climb = 0.05;  // m
  double hold = 0.5;        // s
  double stairs_pitch_deg = 18.0;
  // Placing: each confirmed element lies along the odometry from where the robot's held pitch,
  // less the level pitch (the median over the frames fused flat), first reached half its steepest
  // (at least `min_tilt_deg`) to where it fell below again (at least `min_length` long,
  // `place_width` wide). On stairs the robot tilts before their edges going up (its tracks reach
  // the nosings ahead) and after them going down (it tips over an edge once its middle is past it).
  // The frames about it are then labelled by `view`'s rule, as the training labels are: the network
  // sees a low ramp late, and its runs break up at a flight's ends.
  bool place = true;
  GroundLabelOptions view;
  double min_tilt_deg = 2.0;
  double min_length = 0.3;          // m
  double place_width = 1.0;         // m
  double stairs_up_shift = 0.2;     // m: the edges lie this far on from where it tilts
  double stairs_down_shift = 0.35;  // m: ...this far back
};

// Where the robot drove on a flight or a ramp that the IMU confirmed, by the IMU's pitch (see
// GroundFusionOptions: placing).
struct GroundCrossing {
  GroundClass ground = GroundClass::kFlat;
  double on = 0.0, off = 0.0;  // timestamps: onto it, off it
};

// The fused class of every frame (frames in time order). `imu` and `odometry` may be empty
// (no filtering). `crossings`, where given, receives the crossings placed.
std::vector<GroundClass> fuse_ground_classes(const std::vector<GroundFrame>& frames,
                                             const std::vector<ImuReading>& imu,
                                             const std::vector<OdometryReading>& odometry,
                                             const GroundFusionOptions& options,
                                             std::vector<GroundCrossing>* crossings = nullptr);

// Every stereo frame of a recording read for the classifier: its time and tilt, its features,
// and, where `world` is given (a simulated run's truth/world.scene), the truth's class at the
// run's truth pose (nullopt: looking across a flight, not scored).
struct RunGroundFrames {
  std::vector<double> timestamps;
  std::vector<Tilt> tilts;
  std::vector<std::vector<float>> features;
  std::vector<std::optional<FloorLine>> floors;  // fit_floor of each frame's profile
  std::vector<std::optional<GroundClass>> truth;
  std::vector<Pose3> truth_poses;  // with `world`
};
// `progress(fraction)` is called as frames are read.
bool read_ground_frames(const std::filesystem::path& dataset_directory, const Dataset& dataset,
                        const GroundProfileOptions& profile, const script::Scene* world,
                        const GroundLabelOptions& labels, RunGroundFrames* out,
                        DiagnosticList& diagnostics,
                        const std::function<void(double)>& progress = {});
// One frame's disparity image (CV_16U, disparity x 256): a 16-bit PNG of the calibration's
// size, checked from its header before it is decoded; false with an error naming the file.
bool read_disparity(const std::filesystem::path& file, const CameraCalibration& camera,
                    cv::Mat* out, DiagnosticList& diagnostics);

// A 5 x 5 count of frames: rows the truth, columns the classification.
struct ConfusionMatrix {
  std::array<std::array<std::size_t, kGroundClassCount>, kGroundClassCount> counts{};
  void add(GroundClass truth, GroundClass found) {
    ++counts[static_cast<std::size_t>(truth)][static_cast<std::size_t>(found)];
  }
  std::size_t total() const;
  std::size_t correct() const;
  double accuracy() const;
  std::string to_text() const;  // a table with the classes' names, and recall per row
};

}  // namespace storey::semantics
