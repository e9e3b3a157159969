// A recording's stereo frames read for the stairs and ramps classifier: each frame's disparity
// image, the IMU's tilt at it, its ground profile and features, and the truth's class where the
// run was simulated.
#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include "storey/core/file_io.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/core/time_series.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics {

Tilt tilt_at(const std::vector<ImuReading>& imu, double t) {
  const ImuReading* r = nearest_reading(imu, t);
  return r ? Tilt{r->roll, r->pitch} : Tilt{};
}

// A frame's disparity image: a 16-bit PNG of the calibration's size, its size read from its
// header before it is decoded (a header claiming 10^10 pixels is refused, not allocated).
bool read_disparity(const std::filesystem::path& file, const CameraCalibration& camera,
                    cv::Mat* out, DiagnosticList& diagnostics) {
  std::string why;
  const std::optional<std::string> bytes = read_file(file, &why);
  long long width = 0, height = 0;
  if (!bytes) {
    diagnostics.error({file.string(), 0, 0}, why);
    return false;
  }
  if (!image_header_size(*bytes, &width, &height, &why)) {
    diagnostics.error({file.string(), 0, 0}, "not a 16-bit disparity PNG");
    return false;
  }
  if (width != camera.width || height != camera.height) {
    diagnostics.error({file.string(), 0, 0},
                      fmt::format("the disparity image is {} x {} pixels, the calibration's "
                                  "camera {} x {}",
                                  width, height, camera.width, camera.height));
    return false;
  }
  try {
    *out = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes->size()), CV_8U, const_cast<char*>(bytes->data())),
        cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    out->release();
  }
  if (out->empty() || out->type() != CV_16U || out->cols != width || out->rows != height) {
    diagnostics.error({file.string(), 0, 0}, "not a 16-bit disparity PNG");
    return false;
  }
  return true;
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
    cv::Mat raw;
    if (!read_disparity(file, d.calibration.camera, &raw, diagnostics)) return false;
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
