#include "storey/semantics/ground_classifier.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/ml.hpp>
#include <sstream>

#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/statistics.hpp"
#include "storey/core/time_series.hpp"

namespace storey::semantics {

// The model file built into the library (generated from semantics/models/ground_classifier.yml).
extern const char* const kBuiltinGroundClassifier;

namespace {

constexpr double kHeightScale = 0.2;   // m: heights are read in units of this
constexpr double kSpreadScale = 0.05;  // m
constexpr double kTiltScale = 20.0;    // deg
constexpr int kFormatVersion = 1;

// The points the labels look at: `view`'s, from `near` to `far` along the heading.
int view_points(const GroundLabelOptions& view) {
  int n = 0;
  for (double d = view.near; d <= view.far + 1e-9; d += view.step) ++n;
  return n;
}

// How many of those points, from `at` along `heading`, fall on the rectangle from `foot` along
// `axis`, `length` long and `width` wide.
int view_points_on(const Eigen::Vector2d& at, const Eigen::Vector2d& heading,
                   const Eigen::Vector2d& foot, const Eigen::Vector2d& axis, double length,
                   double width, const GroundLabelOptions& view) {
  const Eigen::Vector2d side(-axis.y(), axis.x());
  int inside = 0;
  for (double d = view.near; d <= view.far + 1e-9; d += view.step) {
    const Eigen::Vector2d q = at + d * heading - foot;
    const double u = q.dot(axis), v = q.dot(side);
    if (u >= 0.0 && u <= length && std::abs(v) <= width / 2.0) ++inside;
  }
  return inside;
}

}  // namespace

struct GroundClassifier::Net {
  cv::Ptr<cv::ml::ANN_MLP> ann;
  int inputs = 0;
};

std::string_view ground_class_name(GroundClass c) {
  switch (c) {
    case GroundClass::kFlat:
      return "flat";
    case GroundClass::kStairsUp:
      return "stairs up";
    case GroundClass::kStairsDown:
      return "stairs down";
    case GroundClass::kRampUp:
      return "ramp up";
    case GroundClass::kRampDown:
      return "ramp down";
  }
  return "?";
}

bool is_stairs(GroundClass c) {
  return c == GroundClass::kStairsUp || c == GroundClass::kStairsDown;
}
bool is_ramp(GroundClass c) {
  return c == GroundClass::kRampUp || c == GroundClass::kRampDown;
}

GroundProfileOptions classifier_profile_options() {
  GroundProfileOptions o;
  o.far_distance = 7.0;
  o.far_bin = 0.5;
  return o;
}

std::vector<float> ground_features(const GroundProfile& profile, Tilt tilt) {
  const std::size_t n = profile.height.size();
  std::vector<float> out;
  out.reserve(3 * n + 2);
  // Missing heights are interpolated between the nearest seen bins (held at the ends), so that
  // a hole in the disparity does not read as a drop to 0.
  std::vector<double> filled(n, 0.0);
  std::vector<int> seen;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(profile.height[i])) seen.push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < n && !seen.empty(); ++i) {
    const auto after = std::lower_bound(seen.begin(), seen.end(), static_cast<int>(i));
    if (after == seen.end()) {
      filled[i] = profile.height[static_cast<std::size_t>(seen.back())];
    } else if (*after == static_cast<int>(i) || after == seen.begin()) {
      filled[i] = profile.height[static_cast<std::size_t>(*after)];
    } else {
      const int a = *(after - 1), b = *after;
      const double t = (static_cast<double>(i) - a) / (b - a);
      filled[i] = (1.0 - t) * profile.height[static_cast<std::size_t>(a)] +
                  t * profile.height[static_cast<std::size_t>(b)];
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(static_cast<float>(std::clamp(filled[i] / kHeightScale, -4.0, 4.0)));
  for (std::size_t i = 0; i < n; ++i) out.push_back(std::isnan(profile.height[i]) ? 0.0f : 1.0f);
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(std::isnan(profile.spread[i])
                      ? 0.0f
                      : static_cast<float>(std::clamp(profile.spread[i] / kSpreadScale, 0.0, 4.0)));
  out.push_back(static_cast<float>(tilt.pitch / kRadiansPerDegree / kTiltScale));
  out.push_back(static_cast<float>(tilt.roll / kRadiansPerDegree / kTiltScale));
  return out;
}

std::optional<GroundClass> truth_ground_class(const script::Scene& world, const Pose3& robot,
                                              const GroundLabelOptions& o) {
  const Eigen::Vector2d heading(std::cos(robot.yaw), std::sin(robot.yaw));
  const int samples = view_points(o);
  struct Vote {
    int count = 0;
    double direction = 0.0;  // cos of the robot's heading against the element's, times its rise
  };
  Vote stairs, ramp;
  for (const script::Element& e : world.elements()) {
    const std::optional<script::FlightFootprint> f = script::flight_footprint(e);
    if (!f) continue;
    const Eigen::Vector2d axis(std::cos(f->yaw), std::sin(f->yaw));
    const int inside = view_points_on(Eigen::Vector2d(robot.x, robot.y), heading,
                                      Eigen::Vector2d(f->x, f->y), axis, f->length, f->width, o);
    Vote& vote = e.kind() == "stairs" ? stairs : ramp;
    if (inside > vote.count) {
      vote.count = inside;
      vote.direction = heading.dot(axis) * (f->rise >= 0 ? 1.0 : -1.0);
    }
  }
  const Vote& v = stairs.count >= ramp.count ? stairs : ramp;
  if (samples == 0 || v.count < o.share * samples) return GroundClass::kFlat;
  if (std::abs(v.direction) < std::cos(o.max_angle_deg * kRadiansPerDegree)) return std::nullopt;
  const bool up = v.direction > 0;
  if (&v == &stairs) return up ? GroundClass::kStairsUp : GroundClass::kStairsDown;
  return up ? GroundClass::kRampUp : GroundClass::kRampDown;
}

// ---- the network --------------------------------------------------------------------------

std::optional<GroundClassifier> GroundClassifier::from_text(const std::string& text,
                                                            std::string* error) {
  try {
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const cv::FileNode info = fs["storey_ground_classifier"];
    if (!fs.isOpened() || info.empty()) {
      if (error) *error = "not a storey ground classifier (no storey_ground_classifier node)";
      return std::nullopt;
    }
    if (static_cast<int>(info["version"]) != kFormatVersion) {
      if (error)
        *error = fmt::format("format version {} (this storey reads {})",
                             static_cast<int>(info["version"]), kFormatVersion);
      return std::nullopt;
    }
    GroundClassifier c;
    c.profile_.min_distance = static_cast<double>(info["min_distance"]);
    c.profile_.max_distance = static_cast<double>(info["max_distance"]);
    c.profile_.bin = static_cast<double>(info["bin"]);
    c.profile_.far_distance = static_cast<double>(info["far_distance"]);
    c.profile_.far_bin = static_cast<double>(info["far_bin"]);
    c.profile_.half_width = static_cast<double>(info["half_width"]);
    c.profile_.min_points = static_cast<int>(info["min_points"]);
    c.profile_.stride = static_cast<int>(info["stride"]);
    auto net = std::make_shared<Net>();
    net->ann = cv::ml::ANN_MLP::create();
    net->ann->read(fs["opencv_ml_ann_mlp"]);
    const cv::Mat layers = net->ann->getLayerSizes();
    if (layers.total() < 2 || !net->ann->isTrained()) {
      if (error) *error = "the network in the file is not trained";
      return std::nullopt;
    }
    net->inputs = layers.at<int>(0);
    const int bins = static_cast<int>(profile_bin_edges(c.profile_).size()) - 1;
    if (net->inputs != 3 * bins + 2 ||
        layers.at<int>(static_cast<int>(layers.total()) - 1) != kGroundClassCount) {
      if (error) *error = "the network's inputs or outputs do not fit its profile";
      return std::nullopt;
    }
    c.net_ = std::move(net);
    return c;
  } catch (const cv::Exception& e) {
    if (error) *error = e.what();
    return std::nullopt;
  }
}

std::optional<GroundClassifier> GroundClassifier::read(const std::filesystem::path& path,
                                                       std::string* error) {
  std::string why;
  const std::optional<std::string> text = read_text_file(path, &why);
  if (!text) {
    if (error) *error = why;
    return std::nullopt;
  }
  return from_text(*text, error);
}

const GroundClassifier& GroundClassifier::builtin() {
  static const GroundClassifier model = [] {
    std::string error;
    std::optional<GroundClassifier> c = from_text(kBuiltinGroundClassifier, &error);
    if (!c) throw std::runtime_error("the built-in ground classifier does not load: " + error);
    return *c;
  }();
  return model;
}

std::string GroundClassifier::to_text() const {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment(
      "storey's stairs and ramps classifier (docs/semantics.md), made by storey train "
      "ground-classifier");
  fs << "storey_ground_classifier"
     << "{";
  fs << "version" << kFormatVersion;
  fs << "classes"
     << "[:";
  for (int i = 0; i < kGroundClassCount; ++i)
    fs << std::string(ground_class_name(static_cast<GroundClass>(i)));
  fs << "]";
  fs << "min_distance" << profile_.min_distance << "max_distance" << profile_.max_distance;
  fs << "bin" << profile_.bin << "far_distance" << profile_.far_distance;
  fs << "far_bin" << profile_.far_bin << "half_width" << profile_.half_width;
  fs << "min_points" << profile_.min_points << "stride" << profile_.stride;
  fs << "}";
  fs << "opencv_ml_ann_mlp"
     << "{";
  net_->ann->write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

bool GroundClassifier::write(const std::filesystem::path& path, std::string* error) const {
  return write_file_atomically(path, to_text(), error);
}

GroundClassifier GroundClassifier::train(const std::vector<std::vector<float>>& features,
                                         const std::vector<GroundClass>& labels,
                                         const GroundProfileOptions& profile,
                                         const GroundTrainingOptions& o) {
  const int inputs = features.empty() ? 0 : static_cast<int>(features.front().size());
  // Rarer classes are repeated (up to `balance` times) so that flat ground does not drown them.
  std::array<std::size_t, kGroundClassCount> count{};
  for (GroundClass l : labels) ++count[static_cast<std::size_t>(l)];
  const std::size_t largest = *std::max_element(count.begin(), count.end());
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::size_t c = count[static_cast<std::size_t>(labels[i])];
    const int copies = std::clamp(static_cast<int>(largest / std::max<std::size_t>(c, 1)), 1,
                                  std::max(1, o.balance));
    for (int k = 0; k < copies; ++k) order.push_back(i);
  }
  cv::Mat samples(static_cast<int>(order.size()), inputs, CV_32F);
  cv::Mat responses(static_cast<int>(order.size()), kGroundClassCount, CV_32F, cv::Scalar(0));
  for (std::size_t r = 0; r < order.size(); ++r) {
    const std::vector<float>& f = features[order[r]];
    std::copy(f.begin(), f.end(), samples.ptr<float>(static_cast<int>(r)));
    responses.at<float>(static_cast<int>(r), static_cast<int>(labels[order[r]])) = 1.0f;
  }
  auto net = std::make_shared<Net>();
  net->inputs = inputs;
  net->ann = cv::ml::ANN_MLP::create();
  std::vector<int> layers = {inputs};
  layers.insert(layers.end(), o.hidden.begin(), o.hidden.end());
  layers.push_back(kGroundClassCount);
  net->ann->setLayerSizes(cv::Mat(layers).reshape(1, 1));
  net->ann->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
  net->ann->setTrainMethod(cv::ml::ANN_MLP::RPROP);
  net->ann->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.iterations, o.epsilon));
  // One thread and a fixed generator: the same data give the same weights.
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  cv::theRNG().state = 0x5eed5eedull;
  net->ann->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses));
  cv::setNumThreads(threads);
  GroundClassifier c;
  c.profile_ = profile;
  c.net_ = std::move(net);
  return c;
}

GroundProbabilities GroundClassifier::classify(const std::vector<float>& features) const {
  GroundProbabilities p{};
  if (!net_ || static_cast<int>(features.size()) != net_->inputs) return p;
  cv::Mat in(1, net_->inputs, CV_32F, const_cast<float*>(features.data()));
  cv::Mat out;
  net_->ann->predict(in, out);
  // The outputs are fitted to 1 for the class and 0 for the others: a softmax makes them sum
  // to one, sharp enough that a clear output wins.
  double sum = 0.0, top = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < kGroundClassCount; ++i) top = std::max(top, double(out.at<float>(0, i)));
  for (int i = 0; i < kGroundClassCount; ++i) {
    p[static_cast<std::size_t>(i)] = std::exp(8.0 * (out.at<float>(0, i) - top));
    sum += p[static_cast<std::size_t>(i)];
  }
  for (double& x : p) x /= sum;
  return p;
}

GroundProbabilities GroundClassifier::classify(const cv::Mat& disparity,
                                               const CameraCalibration& camera, Tilt tilt) const {
  return classify(ground_features(ground_profile(disparity, camera, profile_, tilt), tilt));
}

GroundClass most_likely(const GroundProbabilities& p) {
  return static_cast<GroundClass>(std::max_element(p.begin(), p.end()) - p.begin());
}

Tilt tilt_at(const std::vector<ImuReading>& imu, double t) {
  const ImuReading* r = nearest_reading(imu, t);
  return r ? Tilt{r->roll, r->pitch} : Tilt{};
}

// ---- fusion -------------------------------------------------------------------------------

std::vector<GroundClass> fuse_ground_classes(const std::vector<GroundFrame>& frames,
                                             const std::vector<ImuReading>& imu,
                                             const std::vector<OdometryReading>& odometry,
                                             const GroundFusionOptions& o,
                                             std::vector<GroundCrossing>* placed) {
  if (placed) placed->clear();
  const std::size_t n = frames.size();
  std::vector<GroundClass> out(n, GroundClass::kFlat);
  if (n == 0) return out;
  // Viterbi over the classes: each frame keeps the class before it with probability `stay`.
  constexpr int K = kGroundClassCount;
  const double stay = std::log(std::clamp(o.stay, 1e-6, 1.0 - 1e-6));
  const double move = std::log((1.0 - std::clamp(o.stay, 1e-6, 1.0 - 1e-6)) / (K - 1));
  const auto emit = [&](std::size_t f, int k) {
    return std::log(std::max(frames[f].probabilities[static_cast<std::size_t>(k)], 1e-9));
  };
  std::vector<std::array<double, K>> score(n);
  std::vector<std::array<int, K>> from(n);
  for (int k = 0; k < K; ++k) score[0][static_cast<std::size_t>(k)] = emit(0, k);
  for (std::size_t f = 1; f < n; ++f)
    for (int k = 0; k < K; ++k) {
      double best = -std::numeric_limits<double>::infinity();
      int arg = 0;
      for (int j = 0; j < K; ++j) {
        const double s = score[f - 1][static_cast<std::size_t>(j)] + (j == k ? stay : move);
        if (s > best) best = s, arg = j;
      }
      score[f][static_cast<std::size_t>(k)] = best + emit(f, k);
      from[f][static_cast<std::size_t>(k)] = arg;
    }
  int k = static_cast<int>(std::max_element(score[n - 1].begin(), score[n - 1].end()) -
                           score[n - 1].begin());
  for (std::size_t f = n; f-- > 0;) {
    out[f] = static_cast<GroundClass>(k);
    if (f > 0) k = from[f][static_cast<std::size_t>(k)];
  }
  if (imu.empty() || odometry.size() < 2) return out;

  // The first odometry reading at or after t, or the last.
  const auto odometry_at = [&](double t) {
    return odometry.begin() + static_cast<std::ptrdiff_t>(
                                  std::min(first_at_or_after(odometry, t), odometry.size() - 1));
  };
  // The pitch held for `hold` about each IMU reading (the median over it: a bump's jolt is
  // shorter). REP-103: nose up is a negative pitch.
  std::vector<double> held(imu.size());
  {
    std::vector<double> window;
    for (std::size_t i = 0, lo = 0, hi = 0; i < imu.size(); ++i) {
      while (imu[lo].timestamp < imu[i].timestamp - 0.5 * o.hold) ++lo;
      while (hi < imu.size() && imu[hi].timestamp <= imu[i].timestamp + 0.5 * o.hold) ++hi;
      window.clear();
      for (std::size_t j = lo; j < hi; ++j) window.push_back(imu[j].pitch);
      held[i] = quantile(window, 0.5);
    }
  }
  const auto imu_index = [&](double t) { return first_at_or_after(imu, t); };

  // The level pitch (the IMU's bias): the median over the frames fused flat.
  double level = 0.0;
  {
    std::vector<double> flat;
    for (std::size_t f = 0; f < n; ++f)
      if (out[f] == GroundClass::kFlat) flat.push_back(tilt_at(imu, frames[f].timestamp).pitch);
    level = quantile(std::move(flat), 0.5);
  }

  // The IMU check, run by run of one class that is not flat. The runs it confirms are kept
  // with the stretch of IMU readings the robot drove over them in.
  struct Crossing {
    GroundClass c;
    std::size_t first_frame;
    std::size_t on, off;  // IMU readings: where the robot tilted onto it and came off it
  };
  std::vector<Crossing> crossings;
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a;
    while (b + 1 < n && out[b + 1] == out[a]) ++b;
    if (out[a] != GroundClass::kFlat) {
      const auto start = odometry_at(frames[b].timestamp);
      const Eigen::Vector2d origin(start->pose.x, start->pose.y);
      const Eigen::Vector2d heading(std::cos(start->pose.theta), std::sin(start->pose.theta));
      double reached_time = -1.0;
      for (auto it = start; it != odometry.end(); ++it) {
        double turn = std::remainder(it->pose.theta - start->pose.theta, 2.0 * kPi);
        if (std::abs(turn) > o.max_turn_deg * kRadiansPerDegree) break;
        if ((Eigen::Vector2d(it->pose.x, it->pose.y) - origin).dot(heading) >= o.check_distance) {
          reached_time = it->timestamp;
          break;
        }
      }
      if (reached_time > 0.0) {
        // The height the robot climbed from the run's first frame on (odometry's distance, the
        // IMU's pitch), and its steepest held pitch.
        struct Step {
          double end, ds, pitch;  // the odometry step's end time, its length, the IMU's pitch
        };
        std::vector<Step> steps;
        double climb = 0.0;
        for (auto it = odometry_at(frames[a].timestamp);
             it + 1 != odometry.end() && (it + 1)->timestamp <= reached_time; ++it) {
          steps.push_back({(it + 1)->timestamp,
                           std::hypot((it + 1)->pose.x - it->pose.x, (it + 1)->pose.y - it->pose.y),
                           tilt_at(imu, 0.5 * (it->timestamp + (it + 1)->timestamp)).pitch});
          climb -= std::sin(steps.back().pitch) * steps.back().ds;
        }
        const std::size_t lo = imu_index(frames[a].timestamp), hi = imu_index(reached_time);
        double steepest = 0.0;
        for (std::size_t i = lo; i < hi && i < imu.size(); ++i)
          steepest = std::max(steepest, std::abs(held[i]));
        // Level all the way (no climb): a false positive. Else the robot drove onto it, and
        // how steeply and which way says what it was.
        GroundClass c = GroundClass::kFlat;
        if (std::abs(climb) >= o.min_climb) {
          const bool up = climb > 0.0;
          c = steepest >= o.stairs_pitch_deg * kRadiansPerDegree
                  ? (up ? GroundClass::kStairsUp : GroundClass::kStairsDown)
                  : (up ? GroundClass::kRampUp : GroundClass::kRampDown);
        }
        for (std::size_t f = a; f <= b; ++f) out[f] = c;
        if (c != GroundClass::kFlat) {
          // Where the robot drove on it: about the steepest held pitch (less the level pitch)
          // within the stretch that climbed (or fell) the most, not a threshold's jolt on the
          // way, out to where it falls below half of that.
          const double sign = climb > 0.0 ? -1.0 : 1.0;  // nose up is a negative pitch
          const auto tilt_of = [&](std::size_t i) { return sign * (held[i] - level); };
          double height = 0.0, lowest = 0.0, best = 0.0, lowest_time = frames[a].timestamp;
          double from_time = lowest_time, to_time = lowest_time;
          for (const Step& step : steps) {
            height += std::sin(sign * (step.pitch - level)) * step.ds;
            if (height < lowest) lowest = height, lowest_time = step.end;
            if (height - lowest > best)
              best = height - lowest, from_time = lowest_time, to_time = step.end;
          }
          std::size_t peak = imu.size();
          for (std::size_t i = imu_index(from_time); i < imu_index(to_time) && i < imu.size(); ++i)
            if (peak == imu.size() || tilt_of(i) > tilt_of(peak)) peak = i;
          if (peak < imu.size() && tilt_of(peak) >= o.min_tilt_deg * kRadiansPerDegree) {
            const double half = 0.5 * tilt_of(peak);
            std::size_t on = peak, off = peak;
            while (on > 0 && tilt_of(on - 1) >= half) --on;
            while (off + 1 < imu.size() && tilt_of(off + 1) >= half) ++off;
            crossings.push_back({c, a, on, off});
          }
        }
      }
    }
    a = b + 1;
  }

  // Each crossing placed along the odometry, from where the robot tilted onto it to where it
  // came off, and the frames about it labelled by what they look at, as the training labels
  // are (truth_ground_class's rule on that footprint). The network is late to see a low ramp,
  // and its runs break up at the ends of a flight; the IMU knows where the robot drove on it.
  if (!o.place) return out;
  std::vector<double> travelled(odometry.size(), 0.0);  // m along the odometry
  for (std::size_t i = 1; i < odometry.size(); ++i)
    travelled[i] = travelled[i - 1] + std::hypot(odometry[i].pose.x - odometry[i - 1].pose.x,
                                                 odometry[i].pose.y - odometry[i - 1].pose.y);
  const auto travelled_at = [&](double t) {
    return travelled[static_cast<std::size_t>(odometry_at(t) - odometry.begin())];
  };
  const GroundLabelOptions& view = o.view;
  const int samples = view_points(view);
  double placed_until = -std::numeric_limits<double>::infinity();
  for (const Crossing& x : crossings) {
    const double t_on = imu[x.on].timestamp, t_off = imu[x.off].timestamp;
    if (t_on <= placed_until) continue;  // the same crossing, confirmed by a run before
    const OdometryReading& p_on = *odometry_at(t_on);
    const OdometryReading& p_off = *odometry_at(t_off);
    Eigen::Vector2d foot(p_on.pose.x, p_on.pose.y);
    const Eigen::Vector2d span = Eigen::Vector2d(p_off.pose.x, p_off.pose.y) - foot;
    const double length = span.norm();
    if (length < o.min_length) continue;
    placed_until = t_off;
    if (placed) placed->push_back({x.c, t_on, t_off});
    const Eigen::Vector2d axis = span / length;
    // On stairs the tracks tilt onto the first nosing before the robot's middle reaches the
    // flight going up, and once it is past the top edge going down.
    if (x.c == GroundClass::kStairsUp) foot += o.stairs_up_shift * axis;
    if (x.c == GroundClass::kStairsDown) foot -= o.stairs_down_shift * axis;
    const double s_on = travelled_at(t_on), s_off = travelled_at(t_off);
    // The frames from where the footprint came into view to where the robot left it behind.
    std::size_t f = x.first_frame;
    while (f > 0 && s_on - travelled_at(frames[f - 1].timestamp) <= view.far) --f;
    for (; f < n && travelled_at(frames[f].timestamp) - s_off <= view.far; ++f) {
      if (out[f] != x.c && out[f] != GroundClass::kFlat) continue;  // another element's
      const OdometryReading& r = *odometry_at(frames[f].timestamp);
      const Eigen::Vector2d at(r.pose.x, r.pose.y),
          heading(std::cos(r.pose.theta), std::sin(r.pose.theta));
      if (heading.dot(axis) < std::cos(view.max_angle_deg * kRadiansPerDegree))
        continue;  // looking across
      const int inside = view_points_on(at, heading, foot, axis, length, o.place_width, view);
      out[f] = inside >= view.share * samples ? x.c : GroundClass::kFlat;
    }
  }
  return out;
}

bool read_ground_frames(const std::filesystem::path& dir, const Dataset& d,
                        const GroundProfileOptions& profile, const script::Scene* world,
                        const GroundLabelOptions& labels, RunGroundFrames* out, std::string* error,
                        const std::function<void(double)>& progress) {
  *out = {};
  for (const StereoFrame& f : d.stereo) {
    if (progress)
      progress(static_cast<double>(out->timestamps.size()) / static_cast<double>(d.stereo.size()));
    const std::filesystem::path file = dir / f.disparity;
    std::error_code ec;
    cv::Mat raw;
    if (std::filesystem::is_regular_file(file, ec))
      raw = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
    if (raw.empty() || raw.type() != CV_16U) {
      if (error) *error = fmt::format("{}: not a 16-bit disparity PNG", file.string());
      return false;
    }
    cv::Mat disparity;
    raw.convertTo(disparity, CV_32F, 1.0 / 256.0);
    const Tilt tilt = tilt_at(d.imu, f.timestamp);
    out->timestamps.push_back(f.timestamp);
    out->tilts.push_back(tilt);
    const GroundProfile ahead = ground_profile(disparity, d.calibration.camera, profile, tilt);
    out->features.push_back(ground_features(ahead, tilt));
    out->floors.push_back(fit_floor(ahead, {}));
    if (world && !d.truth.empty()) {
      const Pose3& pose = d.truth[nearest_index(d.truth, f.timestamp)].pose;
      out->truth_poses.push_back(pose);
      out->truth.push_back(truth_ground_class(*world, pose, labels));
    }
  }
  return true;
}

// ---- confusion ------------------------------------------------------------------------------

std::size_t ConfusionMatrix::total() const {
  std::size_t s = 0;
  for (const auto& row : counts)
    for (std::size_t c : row) s += c;
  return s;
}

std::size_t ConfusionMatrix::correct() const {
  std::size_t s = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) s += counts[i][i];
  return s;
}

double ConfusionMatrix::accuracy() const {
  const std::size_t t = total();
  return t ? static_cast<double>(correct()) / static_cast<double>(t) : 0.0;
}

std::string ConfusionMatrix::to_text() const {
  std::string s = fmt::format("{:<12}", "truth \\ found");
  for (int j = 0; j < kGroundClassCount; ++j)
    s += fmt::format(" {:>11}", ground_class_name(static_cast<GroundClass>(j)));
  s += fmt::format(" {:>8}\n", "recall");
  for (int i = 0; i < kGroundClassCount; ++i) {
    std::size_t row = 0;
    s += fmt::format("{:<13}", ground_class_name(static_cast<GroundClass>(i)));
    for (int j = 0; j < kGroundClassCount; ++j) {
      s += fmt::format(" {:>11}", counts[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]);
      row += counts[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    }
    s += row ? fmt::format(
                   " {:>7.1f}%\n",
                   100.0 *
                       static_cast<double>(
                           counts[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)]) /
                       static_cast<double>(row))
             : fmt::format(" {:>8}\n", "-");
  }
  s += fmt::format("accuracy {:.1f}% of {} frames\n", 100.0 * accuracy(), total());
  return s;
}

}  // namespace storey::semantics
