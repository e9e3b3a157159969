#include "storey/core/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/yaml_file.hpp"

namespace storey {
namespace {

// Fixed precision, and never "-0.000000".
std::string num(double v, int digits = 6) {
  std::string s = fmt::format("{:.{}f}", v, digits);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

std::string pose3_yaml(const Pose3& p) {
  return fmt::format("{{x: {}, y: {}, z: {}, roll: {}, pitch: {}, yaw: {}}}", num(p.x), num(p.y),
                     num(p.z), num(p.roll / kRadiansPerDegree), num(p.pitch / kRadiansPerDegree),
                     num(p.yaw / kRadiansPerDegree));
}

// Splits a line into fields (spaces, tabs or commas).
std::vector<std::string> fields(const std::string& line, char separator) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  if (separator == ' ') {
    while (in >> field) out.push_back(field);
  } else {
    while (std::getline(in, field, separator)) out.push_back(field);
  }
  return out;
}

bool to_number(const std::string& text, double* value) {
  try {
    std::size_t used = 0;
    *value = std::stod(text, &used);
    return used == text.size() && std::isfinite(*value);
  } catch (...) {
    return false;
  }
}

// Calls per_line(line_number, text) for each line that is not blank or a comment.
// Rows of a CSV file with the header `columns` (the header line is optional): each row must
// have as many fields as the header names, non-empty, the first `numbers` of them numbers.
template <typename F>
bool each_csv_row(const std::filesystem::path& path, DiagnosticList& diagnostics,
                  const std::string& columns, std::size_t numbers, F per_row) {
  const std::size_t count = fields(columns, ',').size();
  bool first = true;
  return for_each_line(path, diagnostics, [&](std::uint32_t line, const std::string& text) {
    if (first) {
      first = false;
      if (text.rfind("timestamp", 0) == 0) return true;
    }
    const std::vector<std::string> f = fields(text, ',');
    std::vector<double> v(numbers);
    bool ok = f.size() == count;
    for (std::size_t i = 0; ok && i < count; ++i)
      ok = !f[i].empty() && (i >= numbers || to_number(f[i], &v[i]));
    if (!ok) {
      diagnostics.error({path.string(), line, 1}, "expected " + columns);
      return false;
    }
    per_row(f, v);
    return true;
  });
}

Pose3 read_pose3(const YAML::Node& n) {
  Pose3 p;
  p.x = n["x"].as<double>(0.0);
  p.y = n["y"].as<double>(0.0);
  p.z = n["z"].as<double>(0.0);
  p.roll = n["roll"].as<double>(0.0) * kRadiansPerDegree;
  p.pitch = n["pitch"].as<double>(0.0) * kRadiansPerDegree;
  p.yaw = n["yaw"].as<double>(0.0) * kRadiansPerDegree;
  return p;
}

}  // namespace

std::string format_carmen_log(const Dataset& d) {
  std::string out =
      "# storey dataset: laser and odometry in CARMEN format (m, rad, s)\n"
      "# FLASER num_readings [range_readings] x y theta odom_x odom_y odom_theta ipc_timestamp "
      "ipc_hostname logger_timestamp\n"
      "# ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp\n";
  std::size_t o = 0, l = 0;
  while (o < d.odometry.size() || l < d.laser.size()) {
    const bool odom = l >= d.laser.size() ||
                      (o < d.odometry.size() && d.odometry[o].timestamp <= d.laser[l].timestamp);
    if (odom) {
      const OdometryReading& r = d.odometry[o++];
      out += fmt::format("ODOM {} {} {} {} {} {} {} storey {}\n", num(r.pose.x), num(r.pose.y),
                         num(r.pose.theta), num(r.tv), num(r.rv), num(r.accel), num(r.timestamp),
                         num(r.timestamp));
    } else {
      const LaserScan& s = d.laser[l++];
      out += fmt::format("FLASER {}", s.ranges.size());
      for (double r : s.ranges) out += " " + num(r, 3);
      out += fmt::format(" {} {} {} {} {} {} {} storey {}\n", num(s.laser.x), num(s.laser.y),
                         num(s.laser.theta), num(s.odometry.x), num(s.odometry.y),
                         num(s.odometry.theta), num(s.timestamp), num(s.timestamp));
    }
  }
  return out;
}

std::string format_imu_csv(const Dataset& d) {
  std::string out = "timestamp,roll_deg,pitch_deg,yaw_deg,ax,ay,az\n";
  for (const ImuReading& r : d.imu)
    out += fmt::format("{},{},{},{},{},{},{}\n", num(r.timestamp), num(r.roll / kRadiansPerDegree),
                       num(r.pitch / kRadiansPerDegree), num(r.yaw / kRadiansPerDegree), num(r.ax),
                       num(r.ay), num(r.az));
  return out;
}

std::string format_stereo_csv(const Dataset& d) {
  std::string out = "timestamp,left,disparity\n";
  for (const StereoFrame& f : d.stereo)
    out += fmt::format("{},{},{}\n", num(f.timestamp), f.left, f.disparity);
  return out;
}

std::string format_truth_csv(const Dataset& d) {
  std::string out = "timestamp,x,y,z,roll_deg,pitch_deg,yaw_deg,level\n";
  for (const TruthSample& s : d.truth)
    out += fmt::format("{},{},{},{},{},{},{},{}\n", num(s.timestamp), num(s.pose.x), num(s.pose.y),
                       num(s.pose.z), num(s.pose.roll / kRadiansPerDegree),
                       num(s.pose.pitch / kRadiansPerDegree), num(s.pose.yaw / kRadiansPerDegree),
                       s.level);
  return out;
}

std::string format_calibration_yaml(const Calibration& c) {
  const CameraCalibration& k = c.camera;
  return fmt::format(
      "# storey calibration: metres and degrees; poses in the robot frame (x forward, z up)\n"
      "camera:\n"
      "  width: {}\n  height: {}\n  fx: {}\n  fy: {}\n  cx: {}\n  cy: {}\n"
      "  baseline: {}\n"
      "  camera_to_robot: {}\n"
      "laser_to_robot: {}\n"
      "laser_max_range: {}\n",
      k.width, k.height, num(k.fx), num(k.fy), num(k.cx), num(k.cy), num(k.baseline),
      pose3_yaml(k.camera_to_robot), pose3_yaml(c.laser_to_robot), num(c.laser_max_range));
}

std::string format_dataset_yaml(const Dataset& d) {
  std::string out = fmt::format(
      "# storey dataset (docs/dataset-format.md)\n"
      "format: storey-dataset-1\n"
      "name: \"{}\"\n"
      "laser: laser.clf\n"
      "{}{}"
      "calibration: calib.yaml\n"
      "counts: {{laser: {}, odometry: {}, imu: {}, stereo: {}}}\n",
      d.name, d.imu.empty() ? "" : "imu: imu.csv\n",
      d.stereo.empty() ? "" : "stereo: stereo/frames.csv\n", d.laser.size(), d.odometry.size(),
      d.imu.size(), d.stereo.size());
  if (!d.truth.empty())
    out += fmt::format(
        "simulated: {{seed: {}}}\n"
        "truth: {{poses: truth/poses.csv, world: truth/world.glb, script: truth/world.scene}}\n",
        d.seed);
  return out;
}

namespace {

// One CARMEN log read line by line into a dataset: each message's fields checked and parsed; a
// line that is not what its message needs is skipped with a warning (the first 20 of them).
class CarmenReader {
 public:
  CarmenReader(const std::string& file, Dataset* d, DiagnosticList& diagnostics)
      : file_(file), d_(d), diagnostics_(diagnostics) {}

  // Always true: a bad line is skipped, never the end of the log.
  bool read_line(std::uint32_t line, const std::string& text) {
    line_ = line;
    f_ = fields(text, ' ');
    const std::string& type = f_[0];
    if (type == "ODOM") return read_odometry();
    if (type == "FLASER" || type == "RLASER") return read_flaser(type);
    const bool robot = type == "ROBOTLASER1";
    const bool raw =
        type.size() == 9 && type.rfind("RAWLASER", 0) == 0 && type[8] >= '1' && type[8] <= '4';
    if (robot || raw) return read_robot_laser(type, robot);
    if (type == "PARAM") {
      if (f_.size() < 3) return skip("PARAM needs a name and a value");
      d_->parameters.push_back({f_[1], f_[2]});
      return true;
    }
    return true;  // other CARMEN messages (NEFF, TRUEPOS, ...)
  }

  // The warnings of the whole log, after its last line.
  void finish() {
    if (invalid_ranges_ > 0)
      diagnostics_.warning({file_, 0, 0},
                           fmt::format("{} readings were NaN or not positive; they are "
                                       "kept as 0 (no reading)",
                                       invalid_ranges_));
    if (warnings_ > 20)
      diagnostics_.warning(
          {file_, 0, 0}, fmt::format("{} more lines were skipped or out of order", warnings_ - 20));
  }

 private:
  void warn(const std::string& what) {
    if (++warnings_ <= 20) diagnostics_.warning({file_, line_, 1}, what);
  }
  bool skip(const std::string& what) {
    warn("skipped: " + what);
    return true;
  }
  // Fields from..from+count as numbers, into v_.
  bool numbers(std::size_t from, std::size_t count) {
    v_.clear();
    for (std::size_t i = from; i < from + count; ++i) {
      double x = 0;
      if (i >= f_.size() || !to_number(f_[i], &x)) return false;
      v_.push_back(x);
    }
    return true;
  }
  // n ranges from field `from`; NaN and values that are not positive are kept as 0.
  bool ranges(std::size_t from, std::size_t n, std::vector<double>* out) {
    if (from + n > f_.size()) return false;
    for (std::size_t i = from; i < from + n; ++i) {
      double x = 0;
      try {
        x = std::stod(f_[i]);
      } catch (...) {
        return false;
      }
      if (!(x > 0.0) || !std::isfinite(x)) {
        x = 0.0;
        ++invalid_ranges_;
      }
      out->push_back(x);
    }
    return true;
  }
  bool count_at(std::size_t i, std::size_t* n) const {
    double x = 0;
    if (i >= f_.size() || !to_number(f_[i], &x) || x < 0 || x > 100000 || x != std::floor(x))
      return false;
    *n = static_cast<std::size_t>(x);
    return true;
  }
  void stamp(double t) {
    if (t < last_time_ && ++backwards_ <= 5)
      warn(fmt::format("timestamp {:.3f} is earlier than the line before ({:.3f})", t, last_time_));
    last_time_ = std::max(last_time_, t);
  }

  bool read_odometry() {
    if (f_.size() < 10 || !numbers(1, 7))
      return skip("ODOM needs x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp");
    OdometryReading r;
    r.pose = {v_[0], v_[1], v_[2]};
    r.tv = v_[3];
    r.rv = v_[4];
    r.accel = v_[5];
    r.timestamp = v_[6];
    stamp(r.timestamp);
    d_->odometry.push_back(r);
    return true;
  }

  bool read_flaser(const std::string& type) {
    std::size_t n = 0;
    if (!count_at(1, &n)) return skip(type + " needs the number of readings");
    LaserScan s;
    s.sensor = type;
    if (f_.size() < 2 + n + 9 || !ranges(2, n, &s.ranges))
      return skip(
          fmt::format("{} with {} readings needs {} fields, not {}", type, n, n + 11, f_.size()));
    if (!numbers(2 + n, 7)) return skip(type + ": bad pose or timestamp after the readings");
    s.laser = {v_[0], v_[1], v_[2]};
    s.odometry = {v_[3], v_[4], v_[5]};
    s.timestamp = v_[6];
    if (n == 0) return skip(type + " without readings");
    stamp(s.timestamp);
    d_->laser.push_back(std::move(s));
    return true;
  }

  // laser_type start_angle fov resolution max_range accuracy remission_mode n ranges
  // num_remissions remissions [laser pose, robot pose, tv rv, safety x 3] ipc_timestamp …
  bool read_robot_laser(const std::string& type, bool robot) {
    LaserScan s;
    s.sensor = type;
    std::size_t n = 0, m = 0;
    if (!numbers(1, 6) || !count_at(8, &n)) return skip(type + ": bad header before the readings");
    s.start_angle = v_[1];
    s.angular_resolution = v_[3];
    s.max_range = v_[4];
    if (!ranges(9, n, &s.ranges) || !count_at(9 + n, &m) || !numbers(10 + n, m))
      return skip(fmt::format("{}: expected {} readings and the remissions", type, n));
    s.remissions = v_;
    std::size_t at = 10 + n + m;
    if (robot) {
      if (!numbers(at, 11)) return skip("ROBOTLASER1: bad poses after the readings");
      s.laser = {v_[0], v_[1], v_[2]};
      s.odometry = {v_[3], v_[4], v_[5]};
      at += 11;
    } else {
      s.has_pose = false;
    }
    if (f_.size() < at + 3 || !numbers(at, 1))
      return skip(type + ": no timestamp after the readings");
    s.timestamp = v_[0];
    if (n == 0) return skip(type + " without readings");
    stamp(s.timestamp);
    d_->laser.push_back(std::move(s));
    return true;
  }

  const std::string file_;
  Dataset* d_;
  DiagnosticList& diagnostics_;
  std::uint32_t line_ = 0;
  std::vector<std::string> f_;  // the line's fields
  std::vector<double> v_;       // the numbers numbers() read
  std::size_t warnings_ = 0, backwards_ = 0, invalid_ranges_ = 0;
  double last_time_ = -1e300;
};

}  // namespace

bool read_carmen_log(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  const std::string file = path.string();
  const std::size_t scans_before = d->laser.size();
  CarmenReader reader(file, d, diagnostics);
  if (!for_each_line(path, diagnostics, [&](std::uint32_t line, const std::string& text) {
        return reader.read_line(line, text);
      }))
    return false;
  reader.finish();
  if (d->laser.size() == scans_before) {
    diagnostics.error({file, 0, 0}, "no laser scans (FLASER, RLASER, ROBOTLASER1 or RAWLASER)");
    return false;
  }
  return true;
}

bool read_imu_csv(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  return each_csv_row(path, diagnostics, "timestamp,roll_deg,pitch_deg,yaw_deg,ax,ay,az", 7,
                      [&](const std::vector<std::string>& f, const std::vector<double>& v) {
                        (void)f;
                        d->imu.push_back({v[0], v[1] * kRadiansPerDegree, v[2] * kRadiansPerDegree,
                                          v[3] * kRadiansPerDegree, v[4], v[5], v[6]});
                      });
}

bool read_stereo_csv(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  return each_csv_row(path, diagnostics, "timestamp,left,disparity", 1,
                      [&](const std::vector<std::string>& f, const std::vector<double>& v) {
                        d->stereo.push_back({v[0], f[1], f[2]});
                      });
}

bool read_truth_csv(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  return each_csv_row(path, diagnostics, "timestamp,x,y,z,roll_deg,pitch_deg,yaw_deg,level", 7,
                      [&](const std::vector<std::string>& f, const std::vector<double>& v) {
                        d->truth.push_back({v[0],
                                            {v[1], v[2], v[3], v[4] * kRadiansPerDegree,
                                             v[5] * kRadiansPerDegree, v[6] * kRadiansPerDegree},
                                            f[7]});
                      });
}

bool read_calibration_yaml(const std::filesystem::path& path, Calibration* c,
                           DiagnosticList& diagnostics) {
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(path, diagnostics, "cannot open: No such file or directory");
  if (!loaded) return false;
  try {
    const YAML::Node& root = *loaded;
    const YAML::Node cam = root["camera"];
    if (!cam) {
      diagnostics.error({path.string(), 0, 0}, "no 'camera' section");
      return false;
    }
    c->camera.width = cam["width"].as<int>(640);
    c->camera.height = cam["height"].as<int>(480);
    c->camera.fx = cam["fx"].as<double>();
    c->camera.fy = cam["fy"].as<double>();
    c->camera.cx = cam["cx"].as<double>();
    c->camera.cy = cam["cy"].as<double>();
    c->camera.baseline = cam["baseline"].as<double>();
    c->camera.camera_to_robot = read_pose3(cam["camera_to_robot"]);
    c->laser_to_robot = read_pose3(root["laser_to_robot"]);
    c->laser_max_range = root["laser_max_range"].as<double>(30.0);
    return true;
  } catch (const YAML::Exception& e) {
    diagnostics.error({path.string(), static_cast<std::uint32_t>(e.mark.line + 1),
                       static_cast<std::uint32_t>(e.mark.column + 1)},
                      e.msg);
    return false;
  }
}

std::optional<Dataset> read_dataset(const std::filesystem::path& dir, DiagnosticList& diagnostics) {
  Dataset d;
  const std::filesystem::path manifest = dir / "dataset.yaml";
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(manifest, diagnostics, "cannot open: not a storey dataset directory");
  if (!loaded) return std::nullopt;
  const YAML::Node& root = *loaded;
  d.name = root["name"].as<std::string>("");
  if (root["simulated"]) d.seed = root["simulated"]["seed"].as<unsigned long long>(0);
  auto file = [&](const char* key, const char* fallback) {
    return dir / (root[key] ? root[key].as<std::string>() : std::string(fallback));
  };
  bool ok = read_carmen_log(file("laser", "laser.clf"), &d, diagnostics);
  if (root["imu"]) ok = read_imu_csv(file("imu", "imu.csv"), &d, diagnostics) && ok;
  if (root["stereo"])
    ok = read_stereo_csv(file("stereo", "stereo/frames.csv"), &d, diagnostics) && ok;
  if (root["calibration"])
    ok =
        read_calibration_yaml(file("calibration", "calib.yaml"), &d.calibration, diagnostics) && ok;
  if (root["truth"] && root["truth"]["poses"])
    ok = read_truth_csv(dir / root["truth"]["poses"].as<std::string>(), &d, diagnostics) && ok;
  if (!ok) return std::nullopt;
  return d;
}

}  // namespace storey
