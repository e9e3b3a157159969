// The stairs and ramps network (paper 004, section 5): the classes, the features of a frame's
// ground profile, the ANN_MLP's training, reading, writing and classifying, and the confusion
// matrix it is measured by.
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

namespace storey::semantics {

// The model file built into the library (generated from semantics/models/ground_classifier.yml).
extern const char* const kBuiltinGroundClassifier;

namespace {

constexpr double kHeightScale = 0.2;   // m: heights are read in units of this
constexpr double kSpreadScale = 0.05;  // m
constexpr double kTiltScale = 20.0;    // deg
constexpr int kFormatVersion = 1;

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

// ---- the network --------------------------------------------------------------------------

std::optional<GroundClassifier> GroundClassifier::from_text(const std::string& text,
                                                            const std::string& source,
                                                            DiagnosticList& diagnostics) {
  // Every problem reads "not a ground classifier (why)": a file given by --classifier that is
  // something else, or damaged, never shows OpenCV's own text.
  const auto fail = [&](const std::string& why) {
    diagnostics.error({source, 0, 0}, fmt::format("not a ground classifier ({})", why));
    return std::nullopt;
  };
  try {
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    const cv::FileNode info = fs["storey_ground_classifier"];
    if (!fs.isOpened() || info.empty() || !info.isMap()) {
      return fail("no storey_ground_classifier node");
    }
    if (static_cast<int>(info["version"]) != kFormatVersion) {
      return fail(fmt::format("format version {}; this storey reads {}",
                              static_cast<int>(info["version"]), kFormatVersion));
    }
    GroundClassifier c;
    // The profile's numbers, each in a range that keeps its bins few (a bin of 10^-12 m would
    // ask for 10^12 of them).
    std::string bad;
    const auto real = [&](const char* key, double min, double max) {
      const cv::FileNode n = info[key];
      const double v = n.isReal() || n.isInt() ? static_cast<double>(n) : std::nan("");
      if (!(v >= min && v <= max) && bad.empty())
        bad = fmt::format("{} must be a number in {} .. {}", key, min, max);
      return v;
    };
    const auto whole = [&](const char* key, int min, int max) {
      const cv::FileNode n = info[key];
      const int v = n.isInt() ? static_cast<int>(n) : min - 1;
      if ((v < min || v > max) && bad.empty())
        bad = fmt::format("{} must be a whole number in {} .. {}", key, min, max);
      return v;
    };
    c.profile_.min_distance = real("min_distance", 0, 100);
    c.profile_.max_distance = real("max_distance", 0, 100);
    c.profile_.bin = real("bin", 0.001, 10);
    c.profile_.far_distance = real("far_distance", 0, 100);
    c.profile_.far_bin = real("far_bin", 0, 10);
    c.profile_.half_width = real("half_width", 0, 100);
    c.profile_.min_points = whole("min_points", 0, 1000000);
    c.profile_.stride = whole("stride", 1, 1000);
    if (bad.empty() && c.profile_.far_bin > 0 && c.profile_.far_bin < 0.001)
      bad = "far_bin must be 0 or at least 0.001";
    if (!bad.empty()) return fail(bad);
    auto net = std::make_shared<Net>();
    net->ann = cv::ml::ANN_MLP::create();
    net->ann->read(fs["opencv_ml_ann_mlp"]);
    const cv::Mat layers = net->ann->getLayerSizes();
    if (layers.total() < 2 || layers.type() != CV_32S || !net->ann->isTrained()) {
      return fail("the network in the file is not trained");
    }
    net->inputs = layers.at<int>(0);
    const int bins = static_cast<int>(profile_bin_edges(c.profile_).size()) - 1;
    if (net->inputs != 3 * bins + 2 ||
        layers.at<int>(static_cast<int>(layers.total()) - 1) != kGroundClassCount) {
      return fail(fmt::format(
          "the network has {} inputs and {} outputs; its profile gives {} features and there are "
          "{} classes",
          net->inputs, layers.at<int>(static_cast<int>(layers.total()) - 1), 3 * bins + 2,
          kGroundClassCount));
    }
    c.net_ = std::move(net);
    return c;
  } catch (const cv::Exception&) {
    return fail("OpenCV cannot read it as a YAML model");
  }
}

std::optional<GroundClassifier> GroundClassifier::read(const std::filesystem::path& path,
                                                       DiagnosticList& diagnostics) {
  std::string why;
  const std::optional<std::string> text = read_text_file(path, &why);
  if (!text) {
    diagnostics.io_error({path.string(), 0, 0}, why);
    return std::nullopt;
  }
  return from_text(*text, path.string(), diagnostics);
}

const GroundClassifier& GroundClassifier::builtin() {
  static const GroundClassifier model = [] {
    DiagnosticList d;
    std::optional<GroundClassifier> c = from_text(kBuiltinGroundClassifier, "built-in model", d);
    if (!c)
      throw std::runtime_error("the built-in ground classifier does not load: " + d.to_string());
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

bool GroundClassifier::write(const std::filesystem::path& path, DiagnosticList& diagnostics) const {
  std::string why;
  if (write_file_atomically(path, to_text(), &why)) return true;
  diagnostics.io_error({path.string(), 0, 0}, why);
  return false;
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
