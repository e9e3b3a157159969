// A recording's stereo frames read for the stairs and ramps classifier: each frame's disparity
// image, the IMU's tilt at it, its ground profile and features, and the truth's class where the
// run was simulated.
#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include "storey/core/time_series.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics {

Tilt tilt_at(const std::vector<ImuReading>& imu, double t) {
  const ImuReading* r = nearest_reading(imu, t);
  return r ? Tilt{r->roll, r->pitch} : Tilt{};
}

bool read_ground_frames(const std::filesystem::path& dir, const Dataset& d,
                        const GroundProfileOptions& profile, const script::Scene* world,
                        const GroundLabelOptions& labels, RunGroundFrames* out,
                        DiagnosticList& diagnostics, const std::function<void(double)>& progress) {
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
      diagnostics.error({file.string(), 0, 0}, "not a 16-bit disparity PNG");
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

}  // namespace storey::semantics
