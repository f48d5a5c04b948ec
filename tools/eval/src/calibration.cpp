#include "licd/eval/calibration.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "licd/core/so3.hpp"
#include "line_parsing.hpp"

namespace licd::eval {

namespace {

constexpr double kOrthonormalTolerance = 1e-6;
constexpr std::size_t kCalibrationFields = 17;  // t sensor q(4) p(3) dt sigma(7)

// "C" for cam*, "L" for lidar*, empty for anything else.
std::string frame_letter(const std::string& sensor) {
  if (sensor.rfind("cam", 0) == 0) return "C";
  if (sensor.rfind("lidar", 0) == 0) return "L";
  return {};
}

std::vector<double> read_numbers(const YAML::Node& sensor_node, const std::string& sensor,
                                 const std::string& key, std::size_t count) {
  const YAML::Node node = sensor_node[key];
  if (!node) throw std::runtime_error(sensor + ": missing key '" + key + "'");
  const bool scalar_expected = count == 1;
  if (scalar_expected != node.IsScalar() || (!scalar_expected && node.size() != count)) {
    throw std::runtime_error(sensor + "." + key + ": expected " +
                             (scalar_expected ? std::string("a number")
                                              : std::to_string(count) + " numbers"));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node item = scalar_expected ? node : node[i];
    double v = 0.0;
    if (!YAML::convert<double>::decode(item, v) || !std::isfinite(v)) {
      throw std::runtime_error(sensor + "." + key + ": entry " + std::to_string(i) +
                               " is not a finite number");
    }
    values.push_back(v);
  }
  return values;
}

Eigen::Matrix3d checked_rotation(const std::vector<double>& v, const std::string& what) {
  Eigen::Matrix3d R;
  for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = v[static_cast<std::size_t>(k)];
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > kOrthonormalTolerance || R.determinant() <= 0.0) {
    throw std::runtime_error(what + ": not a rotation matrix (|R^T R - I| = " +
                             std::to_string(off) + ", det = " + std::to_string(R.determinant()) +
                             ")");
  }
  return so3::orthonormalize(R);
}

SensorCalibration parse_sensor(const YAML::Node& node, const std::string& sensor,
                               const std::string& S) {
  if (!node.IsMap()) throw std::runtime_error(sensor + ": expected a map");
  SensorCalibration calib;
  calib.R_ItoS = checked_rotation(read_numbers(node, sensor, "R_Ito" + S, 9), sensor + ".R_Ito" + S);
  const auto p = read_numbers(node, sensor, "p_Iin" + S, 3);
  calib.p_IinS = {p[0], p[1], p[2]};
  calib.dt_StoI = read_numbers(node, sensor, "dt_" + S + "toI", 1)[0];
  return calib;
}

}  // namespace

CalibrationSet parse_true_calibration(const std::string& yaml_text) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(std::string("invalid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("expected a map of sensors at the top level");
  CalibrationSet set;
  for (const auto& entry : root) {
    const std::string sensor = entry.first.as<std::string>();
    const std::string S = frame_letter(sensor);
    if (S.empty()) continue;  // other top-level keys are the simulator's metadata
    set[sensor] = parse_sensor(entry.second, sensor, S);
  }
  if (set.empty()) throw std::runtime_error("no sensor (cam*/lidar*) in the calibration file");
  return set;
}

CalibrationSet read_true_calibration(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open calibration file " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  try {
    return parse_true_calibration(text.str());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

namespace {

// Fills a sample from the 17 fields; returns the reason on failure, empty on success.
std::string parse_sample(const std::vector<std::string_view>& fields, CalibrationSample& sample) {
  double v[kCalibrationFields] = {};
  for (std::size_t k = 0; k < kCalibrationFields; ++k) {
    if (k == 1) continue;
    if (!detail::parse_finite(fields[k], v[k])) return "field " + std::to_string(k + 1) + " is not a finite number";
  }
  sample.t = v[0];
  sample.sensor = std::string(fields[1]);
  if (frame_letter(sample.sensor).empty()) return "unknown sensor '" + sample.sensor + "' (expected cam* or lidar*)";
  const Eigen::Quaterniond q_ItoS(v[5], v[2], v[3], v[4]);
  if (std::abs(q_ItoS.norm() - 1.0) > 1e-3) return "quaternion is not unit length";
  sample.estimate.R_ItoS = q_ItoS.normalized().toRotationMatrix();
  sample.estimate.p_IinS = {v[6], v[7], v[8]};
  sample.estimate.dt_StoI = v[9];
  for (int k = 0; k < 7; ++k) sample.sigma(k) = v[10 + k];
  if (sample.sigma.minCoeff() < 0.0) return "negative standard deviation";
  return {};
}

}  // namespace

CalibrationReadResult parse_calibration(std::istream& in) {
  CalibrationReadResult result;
  const auto parse = [&](const std::vector<std::string_view>& fields) -> std::string {
    CalibrationSample sample;
    std::string why = parse_sample(fields, sample);
    if (why.empty()) result.samples.push_back(sample);
    return why;
  };
  detail::read_records(in, kCalibrationFields, "17 fields 't sensor qx qy qz qw px py pz dt' + 7 sigmas",
                       {result.lines_rejected, result.first_error}, parse);
  return result;
}

void write_calibration_line(std::ostream& out, const CalibrationSample& sample) {
  const auto flags = out.flags();
  const auto precision = out.precision();
  const Eigen::Quaterniond q_ItoS(sample.estimate.R_ItoS);
  const Eigen::Vector3d& p = sample.estimate.p_IinS;
  out << std::fixed << std::setprecision(9) << sample.t << ' ' << sample.sensor
      << std::scientific << std::setprecision(17) << ' ' << q_ItoS.x() << ' ' << q_ItoS.y() << ' '
      << q_ItoS.z() << ' ' << q_ItoS.w() << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << ' '
      << sample.estimate.dt_StoI;
  for (int k = 0; k < 7; ++k) out << ' ' << sample.sigma(k);
  out << '\n';
  out.flags(flags);
  out.precision(precision);
}

CalibrationReadResult read_calibration(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open calibration estimate file " + path.string());
  return parse_calibration(in);
}

Vector7d calibration_error(const SensorCalibration& estimate, const SensorCalibration& truth) {
  Vector7d e;
  // R_StoI = R_hat_StoI Exp(dtheta)  =>  dtheta = Log(R_hat_StoI^T R_StoI) = Log(R_hat_ItoS R_ItoS^T)
  e.head<3>() = so3::log(estimate.R_ItoS * truth.R_ItoS.transpose());
  e.segment<3>(3) = truth.p_IinS - estimate.p_IinS;
  e(6) = truth.dt_StoI - estimate.dt_StoI;
  return e;
}

namespace {

void summarize(CalibrationErrorSeries& series) {
  std::array<std::size_t, 7> inside{};
  for (std::size_t i = 0; i < series.t.size(); ++i) {
    for (int k = 0; k < 7; ++k) {
      if (std::abs(series.error[i](k)) <= 3.0 * series.sigma[i](k)) ++inside[static_cast<std::size_t>(k)];
    }
  }
  for (std::size_t k = 0; k < 7; ++k) {
    series.fraction_within_3sigma[k] = static_cast<double>(inside[k]) / static_cast<double>(series.t.size());
  }
  const Vector7d& last = series.error.back();
  series.final_rotation_deg = last.head<3>().norm() * 180.0 / std::numbers::pi;
  series.final_translation_m = last.segment<3>(3).norm();
  series.final_time_offset_s = std::abs(last(6));
}

}  // namespace

std::vector<CalibrationErrorSeries> calibration_errors(
    const std::vector<CalibrationSample>& samples, const CalibrationSet& truth,
    std::size_t* unknown_sensor_samples) {
  std::map<std::string, CalibrationErrorSeries> by_sensor;
  std::size_t unknown = 0;
  for (const auto& sample : samples) {
    const auto it = truth.find(sample.sensor);
    if (it == truth.end()) {
      ++unknown;
      continue;
    }
    auto& series = by_sensor[sample.sensor];
    series.sensor = sample.sensor;
    series.t.push_back(sample.t);
    series.error.push_back(calibration_error(sample.estimate, it->second));
    series.sigma.push_back(sample.sigma);
  }
  if (unknown_sensor_samples != nullptr) *unknown_sensor_samples = unknown;
  std::vector<CalibrationErrorSeries> out;
  for (auto& [name, series] : by_sensor) {
    summarize(series);
    out.push_back(std::move(series));
  }
  return out;
}

}  // namespace licd::eval
