#include "storey/core/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string_view>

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
// The first column is a timestamp, and the rows' timestamps must increase (the readers of a
// recording look readings up by time: a file out of order, or with one time on every row, would
// be read as something else).
template <typename F>
bool each_csv_row(const std::filesystem::path& path, DiagnosticList& diagnostics,
                  const std::string& columns, std::size_t numbers, F per_row) {
  const std::size_t count = fields(columns, ',').size();
  bool first = true, any = false;
  double last = 0.0;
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
    if (any && !(v[0] > last)) {
      diagnostics.error({path.string(), line, 1},
                        fmt::format("timestamps must increase: {} is not after {} on the row "
                                    "before",
                                    f[0], num(last)));
      return false;
    }
    any = true;
    last = v[0];
    return per_row(line, f, v);
  });
}

// A path a dataset file names: relative to the dataset directory and inside it.
bool inside_directory(const std::string& text) {
  const std::filesystem::path p(text);
  return !text.empty() && p.is_relative() && !p.has_root_name() &&
         std::none_of(p.begin(), p.end(), [](const std::filesystem::path& q) { return q == ".."; });
}

// The numbers of a YAML file, each checked where it is: present (or its default), a number,
// finite and in range; every problem an error at its line and column.
class YamlNumbers {
 public:
  YamlNumbers(std::string file, DiagnosticList& diagnostics)
      : file_(std::move(file)), diagnostics_(diagnostics) {}

  // `node[key]` into *out, in [min, max]; missing is an error unless `optional` (then *out is
  // kept). `prefix` names the key's section in messages ("camera.").
  void number(const YAML::Node& node, const char* prefix, const char* key, double min, double max,
              double* out, bool optional = false) {
    // A missing key's node is a "zombie": asking it anything but IsDefined throws.
    const YAML::Node n =
        node.IsDefined() && node.IsMap() ? node[key] : YAML::Node(YAML::NodeType::Undefined);
    if (!n.IsDefined()) {
      if (!optional)
        fail(detail::yaml_location(file_, node), fmt::format("{}{} is missing", prefix, key));
      return;
    }
    double v = 0.0;
    bool ok = n.IsScalar();
    if (ok) {
      try {
        v = n.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(v) || v < min || v > max) {
      const std::string range =
          min == std::numeric_limits<double>::min()
              ? fmt::format("above 0 and at most {}", detail::yaml_number(max))
              : fmt::format("in {} .. {}", detail::yaml_number(min), detail::yaml_number(max));
      fail(detail::yaml_location(file_, n),
           fmt::format("{}{} must be a number {}", prefix, key, range));
      return;
    }
    *out = v;
  }
  void whole(const YAML::Node& node, const char* prefix, const char* key, int min, int max,
             int* out, bool optional) {
    double v = *out;
    const std::size_t before = errors_;
    number(node, prefix, key, min, max, &v, optional);
    if (errors_ == before && v != std::floor(v))
      fail(detail::yaml_location(file_, node[key]),
           fmt::format("{}{} must be a whole number in {} .. {}", prefix, key, min, max));
    else if (errors_ == before)
      *out = static_cast<int>(v);
  }
  // A pose {x, y, z, roll, pitch, yaw} (m, deg); missing keys are 0.
  Pose3 pose(const YAML::Node& node, const char* prefix) {
    Pose3 p;
    if (!node.IsDefined()) return p;
    if (!node.IsMap()) {
      fail(detail::yaml_location(file_, node),
           fmt::format("{} must be {{x, y, z, roll, pitch, yaw}}", prefix));
      return p;
    }
    const std::string dot = std::string(prefix) + ".";
    number(node, dot.c_str(), "x", -1e3, 1e3, &p.x, true);
    number(node, dot.c_str(), "y", -1e3, 1e3, &p.y, true);
    number(node, dot.c_str(), "z", -1e3, 1e3, &p.z, true);
    double roll = 0, pitch = 0, yaw = 0;
    number(node, dot.c_str(), "roll", -360, 360, &roll, true);
    number(node, dot.c_str(), "pitch", -360, 360, &pitch, true);
    number(node, dot.c_str(), "yaw", -360, 360, &yaw, true);
    p.roll = roll * kRadiansPerDegree;
    p.pitch = pitch * kRadiansPerDegree;
    p.yaw = yaw * kRadiansPerDegree;
    return p;
  }
  bool ok() const { return errors_ == 0; }

 private:
  void fail(const SourceLocation& at, const std::string& message) {
    ++errors_;
    diagnostics_.error(at, message);
  }
  std::string file_;
  DiagnosticList& diagnostics_;
  std::size_t errors_ = 0;
};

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

std::size_t carmen_readings_per_half_turn(std::size_t readings) {
  if (readings == 181) return 180;
  if (readings == 361) return 360;
  return std::max<std::size_t>(readings, 1);
}

double carmen_angular_step(std::size_t readings) {
  return 3.14159265358979323846 / static_cast<double>(carmen_readings_per_half_turn(readings));
}

ScanClock scan_clock(const std::vector<LaserScan>& scans, double max_jitter) {
  std::vector<double> timestamps;
  timestamps.reserve(scans.size());
  for (const LaserScan& s : scans) timestamps.push_back(s.timestamp);
  return timestamp_clock(timestamps, max_jitter);
}

ScanClock timestamp_clock(const std::vector<double>& t, double max_jitter) {
  constexpr double kMaxGap = 86400.0;  // s; a longer pause between two scans is a broken clock
  ScanClock clock;
  if (t.size() < 2) {
    clock.problem = "fewer than two scans";
    return clock;
  }
  std::size_t backwards = 0, standing = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) {
      clock.problem = fmt::format("scan {} has no finite timestamp", i + 1);
      return clock;
    }
    if (i == 0) continue;
    const double step = t[i] - t[i - 1];
    if (step < -max_jitter) {
      clock.problem = fmt::format("the timestamps go back {:.6g} s at scan {}", -step, i + 1);
      return clock;
    }
    if (step > kMaxGap) {
      clock.problem = fmt::format("the timestamps jump {:.6g} s at scan {}", step, i + 1);
      return clock;
    }
    if (step < 0.0) ++backwards;
    if (step == 0.0) ++standing;
  }
  clock.backwards = backwards;
  const std::size_t steps = t.size() - 1;
  if (standing * 2 > steps) {
    clock.problem =
        fmt::format("{} of {} scans have the timestamp of the scan before", standing, steps);
    return clock;
  }
  if (backwards * 20 > steps) {
    clock.problem = fmt::format("{} of {} scans have a timestamp earlier than the scan before",
                                backwards, steps);
    return clock;
  }
  clock.seconds = t.back() - t.front();
  if (!(clock.seconds > 0.0)) {
    clock.problem = "the last scan is not later than the first";
    clock.seconds = 0.0;
    return clock;
  }
  clock.usable = true;
  return clock;
}

namespace {

// A field of a line and its column (1-based).
struct Field {
  std::string_view text;
  std::uint32_t column = 0;
};

// A number as strtod reads it, the whole field; beyond a double's range it is +-inf (std::stod
// would throw), which the callers tell from a finite value.
bool parse_double(std::string_view text, double* value) {
  if (text.empty() || text.size() > 512) return false;
  const std::string copy(text);
  char* end = nullptr;
  *value = std::strtod(copy.c_str(), &end);
  return end == copy.c_str() + copy.size();
}

// One CARMEN log read line by line into a dataset: each message's fields checked and parsed; a
// line that is not what its message needs is skipped with a warning at its line and column
// (the first 20 of them).
class CarmenReader {
 public:
  CarmenReader(const std::string& file, Dataset* d, DiagnosticList& diagnostics,
               const CarmenLimits& limits)
      : file_(file), d_(d), diagnostics_(diagnostics), limits_(limits) {}

  // Always true: a bad line is skipped, never the end of the log.
  bool read_line(std::uint32_t line, const std::string& text) {
    line_ = line;
    if (!split(text)) return true;
    const std::string_view type = f_[0].text;
    if (type == "ODOM") return read_odometry();
    if (type == "FLASER" || type == "RLASER") return read_flaser(std::string(type));
    const bool robot = type == "ROBOTLASER1";
    const bool raw =
        type.size() == 9 && type.rfind("RAWLASER", 0) == 0 && type[8] >= '1' && type[8] <= '4';
    if (robot || raw) return read_robot_laser(std::string(type), robot);
    if (type == "PARAM") {
      if (f_.size() < 3) return skip("PARAM needs a name and a value", 1);
      d_->parameters.push_back({std::string(f_[1].text), std::string(f_[2].text)});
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
  // The line's fields (spaces or tabs), unless it has more than any message of at most
  // max_readings readings and remissions has: those are counted first, so that a long line of
  // short fields costs no more memory than the line.
  bool split(const std::string& text) {
    const std::size_t most = 2 * limits_.max_readings + 30;
    std::size_t count = 0;
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] != ' ' && text[i] != '\t' &&
          (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t'))
        ++count;
    f_.clear();
    if (count > most) {
      skip(fmt::format("{} fields, more than a message of at most {} readings has", count,
                       limits_.max_readings),
           1);
      return false;
    }
    f_.reserve(count);
    for (std::size_t i = 0; i < text.size();) {
      if (text[i] == ' ' || text[i] == '\t') {
        ++i;
        continue;
      }
      const std::size_t from = i;
      while (i < text.size() && text[i] != ' ' && text[i] != '\t') ++i;
      f_.push_back(
          {std::string_view(text).substr(from, i - from), static_cast<std::uint32_t>(from + 1)});
    }
    return !f_.empty();
  }
  // The column of field i; the line's start where it has fewer (the message says how many).
  std::uint32_t column(std::size_t i) const { return i < f_.size() ? f_[i].column : 1; }
  void warn(const std::string& what, std::uint32_t column) {
    if (++warnings_ <= 20) diagnostics_.warning({file_, line_, column}, what);
  }
  bool skip(const std::string& what, std::uint32_t column) {
    warn("skipped: " + what, column);
    return true;
  }
  // Fields from..from+count as finite numbers, into v_; else bad_ is the field that is not.
  bool numbers(std::size_t from, std::size_t count) {
    v_.clear();
    for (std::size_t i = from; i < from + count; ++i) {
      double x = 0;
      if (i >= f_.size() || !parse_double(f_[i].text, &x) || !std::isfinite(x)) {
        bad_ = i;
        return false;
      }
      v_.push_back(x);
    }
    return true;
  }
  // n ranges from field `from`. A reading beyond a double's range or "inf" is no return (kept
  // as +inf, the laser's maximum); NaN and values that are not positive are kept as 0.
  bool ranges(std::size_t from, std::size_t n, std::vector<double>* out) {
    out->reserve(n);
    for (std::size_t i = from; i < from + n; ++i) {
      double x = 0;
      if (i >= f_.size() || !parse_double(f_[i].text, &x)) {
        bad_ = i;
        return false;
      }
      if (x == std::numeric_limits<double>::infinity()) {
        // no return
      } else if (!(x > 0.0) || !std::isfinite(x)) {
        x = 0.0;
        ++invalid_ranges_;
      }
      out->push_back(x);
    }
    return true;
  }
  // A count of readings at field i: a whole number from 0 to max_readings, else a skip.
  bool count_at(std::size_t i, std::size_t* n, const std::string& what) {
    double x = 0;
    if (i >= f_.size() || !parse_double(f_[i].text, &x) || !(x >= 0) ||
        x > static_cast<double>(limits_.max_readings) || x != std::floor(x)) {
      skip(fmt::format("{} '{}' is not a whole number from 0 to {}", what,
                       i < f_.size() ? std::string(f_[i].text.substr(0, 40)) : std::string(),
                       limits_.max_readings),
           column(i));
      return false;
    }
    *n = static_cast<std::size_t>(x);
    return true;
  }
  // A field that is not what its place needs.
  bool skip_bad(const std::string& type, const std::string& what) {
    if (bad_ >= f_.size()) return skip(fmt::format("{} ends before {}", type, what), 1);
    return skip(fmt::format("{}: field {} ('{}') of {} is not a number", type, bad_ + 1,
                            std::string(f_[bad_].text.substr(0, 40)), what),
                column(bad_));
  }
  // Exactly `count` fields.
  bool has_fields(const std::string& what, std::size_t count) {
    if (f_.size() == count) return true;
    skip(fmt::format("{} needs {} fields, not {}", what, count, f_.size()), column(count));
    return false;
  }
  void stamp(double t) {
    if (t < last_time_ && ++backwards_ <= 5)
      warn(fmt::format("timestamp {:.3f} is earlier than the line before ({:.3f})", t, last_time_),
           1);
    last_time_ = std::max(last_time_, t);
  }

  bool read_odometry() {
    if (!has_fields("ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp", 10))
      return true;
    if (!numbers(1, 7)) return skip_bad("ODOM", "x y theta tv rv accel ipc_timestamp");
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
    if (!count_at(1, &n, type + ": the number of readings")) return true;
    if (n == 0) return skip(type + " without readings", column(1));
    LaserScan s;
    s.sensor = type;
    s.line = line_;
    if (!has_fields(fmt::format("{} with {} readings", type, n), n + 11)) return true;
    if (!ranges(2, n, &s.ranges)) return skip_bad(type, "the readings");
    if (!numbers(2 + n, 7))
      return skip_bad(type, "x y theta odom_x odom_y odom_theta ipc_timestamp");
    s.laser = {v_[0], v_[1], v_[2]};
    s.odometry = {v_[3], v_[4], v_[5]};
    s.timestamp = v_[6];
    stamp(s.timestamp);
    d_->laser.push_back(std::move(s));
    return true;
  }

  // laser_type start_angle fov resolution max_range accuracy remission_mode n ranges
  // num_remissions remissions [laser pose, robot pose, tv rv, safety x 3] ipc_timestamp
  // ipc_hostname logger_timestamp
  bool read_robot_laser(const std::string& type, bool robot) {
    LaserScan s;
    s.sensor = type;
    s.line = line_;
    std::size_t n = 0, m = 0;
    if (!numbers(1, 6))
      return skip_bad(type, "laser_type start_angle fov resolution max_range accuracy");
    // Angles of a turn or two at most: beyond, a reading's direction is noise.
    constexpr double kMaxAngle = 4.0 * 3.14159265358979323846;
    if (std::abs(v_[1]) > kMaxAngle || std::abs(v_[3]) > kMaxAngle)
      return skip(fmt::format("{}: start angle {} or resolution {} is not an angle within two "
                              "turns",
                              type, v_[1], v_[3]),
                  column(2));
    s.start_angle = v_[1];
    s.angular_resolution = v_[3];
    s.max_range = v_[4];
    if (!count_at(8, &n, type + ": the number of readings")) return true;
    if (!ranges(9, n, &s.ranges)) return skip_bad(type, "the readings");
    if (!count_at(9 + n, &m, type + ": the number of remissions")) return true;
    if (!numbers(10 + n, m)) return skip_bad(type, "the remissions");
    s.remissions = v_;
    std::size_t at = 10 + n + m;
    const std::size_t count = at + (robot ? 11 : 0) + 3;
    if (!has_fields(fmt::format("{} with {} readings and {} remissions", type, n, m), count))
      return true;
    if (robot) {
      if (!numbers(at, 11))
        return skip_bad(type, "the laser and robot poses, tv rv and the safety distances");
      s.laser = {v_[0], v_[1], v_[2]};
      s.odometry = {v_[3], v_[4], v_[5]};
      at += 11;
    } else {
      s.has_pose = false;
    }
    if (!numbers(at, 1)) return skip_bad(type, "ipc_timestamp");
    s.timestamp = v_[0];
    if (n == 0) return skip(type + " without readings", column(8));
    stamp(s.timestamp);
    d_->laser.push_back(std::move(s));
    return true;
  }

  const std::string file_;
  Dataset* d_;
  DiagnosticList& diagnostics_;
  const CarmenLimits& limits_;
  std::uint32_t line_ = 0;
  std::vector<Field> f_;   // the line's fields
  std::vector<double> v_;  // the numbers numbers() read
  std::size_t bad_ = 0;    // the field numbers() or ranges() could not read
  std::size_t warnings_ = 0, backwards_ = 0, invalid_ranges_ = 0;
  double last_time_ = -1e300;
};

// After the lines: a log without scans is an error.
bool finish_carmen_log(CarmenReader& reader, const std::string& file, const Dataset& d,
                       std::size_t scans_before, DiagnosticList& diagnostics) {
  reader.finish();
  if (d.laser.size() == scans_before) {
    diagnostics.error({file, 0, 0}, "no laser scans (FLASER, RLASER, ROBOTLASER1 or RAWLASER)");
    return false;
  }
  return true;
}

}  // namespace

bool read_carmen_log(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics,
                     const CarmenLimits& limits) {
  const std::string file = path.string();
  const std::size_t scans_before = d->laser.size();
  CarmenReader reader(file, d, diagnostics, limits);
  d->laser_file = file;
  if (!for_each_line(
          path, diagnostics,
          [&](std::uint32_t line, const std::string& text) { return reader.read_line(line, text); },
          limits.lines))
    return false;
  return finish_carmen_log(reader, file, *d, scans_before, diagnostics);
}

bool parse_carmen_log(std::string_view bytes, const std::string& name, Dataset* d,
                      DiagnosticList& diagnostics, const CarmenLimits& limits) {
  const std::size_t scans_before = d->laser.size();
  CarmenReader reader(name, d, diagnostics, limits);
  d->laser_file = name;
  if (!for_each_line_of(
          bytes, name, diagnostics,
          [&](std::uint32_t line, const std::string& text) { return reader.read_line(line, text); },
          limits.lines))
    return false;
  return finish_carmen_log(reader, name, *d, scans_before, diagnostics);
}

bool read_imu_csv(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  return each_csv_row(
      path, diagnostics, "timestamp,roll_deg,pitch_deg,yaw_deg,ax,ay,az", 7,
      [&](std::uint32_t, const std::vector<std::string>&, const std::vector<double>& v) {
        d->imu.push_back({v[0], v[1] * kRadiansPerDegree, v[2] * kRadiansPerDegree,
                          v[3] * kRadiansPerDegree, v[4], v[5], v[6]});
        return true;
      });
}

bool read_stereo_csv(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  return each_csv_row(
      path, diagnostics, "timestamp,left,disparity", 1,
      [&](std::uint32_t line, const std::vector<std::string>& f, const std::vector<double>& v) {
        if (!inside_directory(f[1]) || !inside_directory(f[2])) {
          diagnostics.error({path.string(), line, 1},
                            "a frame's images must be files in the dataset "
                            "directory (relative paths without '..')");
          return false;
        }
        d->stereo.push_back({v[0], f[1], f[2]});
        return true;
      });
}

bool read_truth_csv(const std::filesystem::path& path, Dataset* d, DiagnosticList& diagnostics) {
  return each_csv_row(
      path, diagnostics, "timestamp,x,y,z,roll_deg,pitch_deg,yaw_deg,level", 7,
      [&](std::uint32_t, const std::vector<std::string>& f, const std::vector<double>& v) {
        d->truth.push_back({v[0],
                            {v[1], v[2], v[3], v[4] * kRadiansPerDegree, v[5] * kRadiansPerDegree,
                             v[6] * kRadiansPerDegree},
                            f[7]});
        return true;
      });
}

bool read_calibration_yaml(const std::filesystem::path& path, Calibration* c,
                           DiagnosticList& diagnostics) {
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(path, diagnostics, "cannot open: No such file or directory");
  if (!loaded) return false;
  const YAML::Node& root = *loaded;
  const YAML::Node cam = root.IsMap() ? root["camera"] : YAML::Node(YAML::NodeType::Undefined);
  if (!cam.IsDefined() || !cam.IsMap()) {
    diagnostics.error(detail::yaml_location(path.string(), cam.IsDefined() ? cam : root),
                      "no 'camera' section");
    return false;
  }
  // The ranges hold any real camera and robot: a focal length up to 10^5 pixels, a baseline up
  // to 10 m, sensors within a kilometre of the robot's origin.
  Calibration read = *c;
  YamlNumbers n(path.string(), diagnostics);
  constexpr double kAbove0 = std::numeric_limits<double>::min();
  read.camera.width = 640;
  read.camera.height = 480;
  n.whole(cam, "camera.", "width", 1, 100000, &read.camera.width, true);
  n.whole(cam, "camera.", "height", 1, 100000, &read.camera.height, true);
  n.number(cam, "camera.", "fx", kAbove0, 1e5, &read.camera.fx);
  n.number(cam, "camera.", "fy", kAbove0, 1e5, &read.camera.fy);
  n.number(cam, "camera.", "cx", -1e5, 1e5, &read.camera.cx);
  n.number(cam, "camera.", "cy", -1e5, 1e5, &read.camera.cy);
  n.number(cam, "camera.", "baseline", kAbove0, 10, &read.camera.baseline);
  read.camera.camera_to_robot = n.pose(cam["camera_to_robot"], "camera.camera_to_robot");
  read.laser_to_robot = n.pose(root["laser_to_robot"], "laser_to_robot");
  read.laser_max_range = 30.0;
  n.number(root, "", "laser_max_range", kAbove0, 1e4, &read.laser_max_range, true);
  if (!n.ok()) return false;
  *c = read;
  return true;
}

std::optional<Dataset> read_dataset(const std::filesystem::path& dir, DiagnosticList& diagnostics,
                                    const CarmenLimits& limits) {
  Dataset d;
  const std::filesystem::path manifest = dir / "dataset.yaml";
  const std::string where = manifest.string();
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(manifest, diagnostics, "cannot open: not a storey dataset directory");
  if (!loaded) return std::nullopt;
  const YAML::Node& root = *loaded;
  if (!root.IsMap()) {
    diagnostics.error(detail::yaml_location(where, root),
                      "expected a dataset manifest: format, laser, imu, stereo, calibration");
    return std::nullopt;
  }
  bool ok = true;
  // A text value of the manifest; an error at it when it is not one.
  const auto text = [&](const YAML::Node& n, const char* key, std::string* out) {
    if (!n.IsDefined()) return false;
    if (!n.IsScalar()) {
      diagnostics.error(detail::yaml_location(where, n), fmt::format("'{}' must be text", key));
      ok = false;
      return false;
    }
    *out = n.Scalar();
    return true;
  };
  text(root["name"], "name", &d.name);
  if (const YAML::Node sim = root["simulated"]; sim.IsDefined() && !sim.IsMap()) {
    diagnostics.error(detail::yaml_location(where, sim), "'simulated' must be {seed}");
    ok = false;
  } else if (sim.IsDefined()) {
    double seed = 0;
    YamlNumbers n(where, diagnostics);
    n.number(sim, "simulated.", "seed", 0, 9007199254740992.0, &seed, true);
    if (n.ok() && seed == std::floor(seed))
      d.seed = static_cast<unsigned long long>(seed);
    else if (n.ok())
      diagnostics.error(detail::yaml_location(where, sim["seed"]),
                        "simulated.seed must be a whole number");
    ok = n.ok() && ok;
  }
  // The file a key names (or its usual name), inside the dataset directory.
  const auto file = [&](const YAML::Node& n, const char* key, const char* fallback,
                        std::filesystem::path* out) {
    std::string name = fallback;
    if (n.IsDefined() && !text(n, key, &name)) return false;
    if (!inside_directory(name)) {
      diagnostics.error(detail::yaml_location(where, n),
                        fmt::format("'{}' must name a file in the dataset directory", key));
      ok = false;
      return false;
    }
    *out = dir / name;
    return true;
  };
  std::filesystem::path path;
  if (file(root["laser"], "laser", "laser.clf", &path))
    ok = read_carmen_log(path, &d, diagnostics, limits) && ok;
  if (root["imu"] && file(root["imu"], "imu", "imu.csv", &path))
    ok = read_imu_csv(path, &d, diagnostics) && ok;
  if (root["stereo"] && file(root["stereo"], "stereo", "stereo/frames.csv", &path))
    ok = read_stereo_csv(path, &d, diagnostics) && ok;
  if (root["calibration"] && file(root["calibration"], "calibration", "calib.yaml", &path))
    ok = read_calibration_yaml(path, &d.calibration, diagnostics) && ok;
  if (const YAML::Node truth = root["truth"]; truth.IsDefined()) {
    if (!truth.IsMap()) {
      diagnostics.error(detail::yaml_location(where, truth),
                        "'truth' must be {poses, world, script}");
      ok = false;
    } else if (truth["poses"] && file(truth["poses"], "truth.poses", "", &path)) {
      ok = read_truth_csv(path, &d, diagnostics) && ok;
    }
  }
  if (!ok) return std::nullopt;
  return d;
}

}  // namespace storey
