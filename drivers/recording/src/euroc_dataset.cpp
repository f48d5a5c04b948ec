#include "licd/drivers/recording/euroc_dataset.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <yaml-cpp/yaml.h>

namespace licd::recording {
namespace {

// OpenCV writes "%YAML:1.0" as the first line; yaml-cpp rejects it as a directive.
std::string without_opencv_directive(const std::string& text) {
  if (text.rfind("%YAML:", 0) != 0) return text;
  const std::size_t eol = text.find('\n');
  return eol == std::string::npos ? std::string() : text.substr(eol + 1);
}

YAML::Node load_yaml(const std::string& text, const std::string& origin) {
  try {
    YAML::Node root = YAML::Load(without_opencv_directive(text));
    if (!root.IsMap()) throw EurocError(origin + ": expected a mapping of keys");
    return root;
  } catch (const YAML::Exception& e) {
    throw EurocError(origin + ": not valid YAML: " + e.what());
  }
}

double number(const YAML::Node& node, const std::string& key, const std::string& origin) {
  double value = 0;
  try {
    if (!node.IsScalar()) throw EurocError(origin + ": key '" + key + "': expected a number");
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    throw EurocError(origin + ": key '" + key + "': expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) throw EurocError(origin + ": key '" + key + "': not finite");
  return value;
}

std::vector<double> numbers(const YAML::Node& node, std::size_t count, const std::string& key,
                            const std::string& origin) {
  if (!node.IsSequence() || node.size() != count) {
    throw EurocError(origin + ": key '" + key + "': expected a list of " + std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(number(node[i], key + "[" + std::to_string(i) + "]", origin));
  return out;
}

// T_BS: {rows: 4, cols: 4, data: [16 numbers, row-major]}; identity when absent.
Eigen::Matrix4d read_T_BS(const YAML::Node& root, const std::string& origin) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const YAML::Node node = root["T_BS"];
  if (!node) return T;
  if (!node.IsMap() || !node["data"]) throw EurocError(origin + ": key 'T_BS.data': missing");
  const auto data = numbers(node["data"], 16, "T_BS.data", origin);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = data[static_cast<std::size_t>(4 * r + c)];
  }
  return T;
}

double optional_number(const YAML::Node& root, const char* key, const std::string& origin) {
  const YAML::Node node = root[key];
  return node ? number(node, key, origin) : 0.0;
}

DistortionModel distortion_model(const std::string& name, const std::string& origin) {
  if (name == "radial-tangential" || name == "radtan" || name == "plumb_bob") return DistortionModel::RadialTangential;
  if (name == "equidistant" || name == "equi" || name == "fisheye") return DistortionModel::Equidistant;
  throw EurocError(origin + ": key 'distortion_model': unknown model '" + name +
                   "' (radial-tangential or equidistant)");
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  return R;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::optional<ImuSample> parse_imu_row(std::string_view line) {
  std::array<double, 6> v{};
  std::int64_t stamp = -1;
  std::size_t field = 0;
  while (field < 7) {
    const std::size_t comma = line.find(',');
    const std::string_view text = trim(line.substr(0, comma));
    const char* end = text.data() + text.size();
    std::from_chars_result r{};
    if (field == 0) {
      r = std::from_chars(text.data(), end, stamp);
    } else {
      r = std::from_chars(text.data(), end, v[field - 1]);
    }
    if (r.ec != std::errc() || r.ptr != end || text.empty()) return std::nullopt;
    ++field;
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  if (field < 7 || stamp < 0) return std::nullopt;
  if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); })) return std::nullopt;
  ImuSample s;
  s.stamp = Stamp{stamp, stamp, stamp};
  s.w_m = Eigen::Vector3d(v[0], v[1], v[2]);
  s.a_m = Eigen::Vector3d(v[3], v[4], v[5]);
  return s;
}

}  // namespace

std::string read_text_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw EurocError(file.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

EurocImuSensor parse_euroc_imu_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root = load_yaml(text, origin);
  if (root["imu0"] && root["imu0"].IsMap()) root = root["imu0"];  // Kalibr imu chain
  EurocImuSensor out;
  out.T_BS = read_T_BS(root, origin);
  out.rate_hz = root["rate_hz"] ? optional_number(root, "rate_hz", origin) : optional_number(root, "update_rate", origin);
  const char* keys[] = {"gyroscope_noise_density", "gyroscope_random_walk", "accelerometer_noise_density",
                        "accelerometer_random_walk"};
  const int present = static_cast<int>(std::count_if(std::begin(keys), std::end(keys), [&](const char* k) { return root[k].IsDefined(); }));
  if (present == 0) return out;
  if (present != 4) throw EurocError(origin + ": the four IMU noise keys go together (" + keys[0] + ", ...)");
  estimator::ImuNoise noise;
  noise.gyro_noise_density = number(root[keys[0]], keys[0], origin);
  noise.gyro_random_walk = number(root[keys[1]], keys[1], origin);
  noise.accel_noise_density = number(root[keys[2]], keys[2], origin);
  noise.accel_random_walk = number(root[keys[3]], keys[3], origin);
  if (noise.gyro_noise_density <= 0 || noise.gyro_random_walk <= 0 || noise.accel_noise_density <= 0 ||
      noise.accel_random_walk <= 0) {
    throw EurocError(origin + ": IMU noise densities must be positive");
  }
  out.noise = noise;
  return out;
}

EurocCameraSensor parse_euroc_camera_yaml(const std::string& text, const std::string& origin) {
  const YAML::Node root = load_yaml(text, origin);
  EurocCameraSensor out;
  out.T_BS = read_T_BS(root, origin);
  out.rate_hz = optional_number(root, "rate_hz", origin);
  if (root["camera_model"] && root["camera_model"].Scalar() != "pinhole") {
    throw EurocError(origin + ": key 'camera_model': only pinhole is supported, got '" + root["camera_model"].Scalar() + "'");
  }
  if (!root["intrinsics"]) throw EurocError(origin + ": key 'intrinsics': missing");
  if (!root["resolution"]) throw EurocError(origin + ": key 'resolution': missing");
  const auto k = numbers(root["intrinsics"], 4, "intrinsics", origin);
  const auto res = numbers(root["resolution"], 2, "resolution", origin);
  CameraIntrinsics& in = out.intrinsics;
  in.fx = k[0];
  in.fy = k[1];
  in.cx = k[2];
  in.cy = k[3];
  in.width = static_cast<int>(res[0]);
  in.height = static_cast<int>(res[1]);
  if (in.fx <= 0 || in.fy <= 0 || in.width <= 0 || in.height <= 0 || res[0] > 1e5 || res[1] > 1e5) {
    throw EurocError(origin + ": non-positive focal length or resolution");
  }
  const YAML::Node model = root["distortion_model"];
  in.distortion_model = distortion_model(model && model.IsScalar() ? model.Scalar() : "radial-tangential", origin);
  const YAML::Node coeffs = root["distortion_coefficients"] ? root["distortion_coefficients"] : root["distortion_coeffs"];
  if (coeffs) {
    const auto d = numbers(coeffs, 4, "distortion_coefficients", origin);
    std::copy(d.begin(), d.end(), in.distortion.begin());
  }
  return out;
}

camera::CameraImuExtrinsics camera_imu_extrinsics(const Eigen::Matrix4d& T_BS_cam, const Eigen::Matrix4d& T_BS_imu) {
  // T_ItoC maps IMU coordinates into the camera's: p_inC = T_BS_cam^-1 T_BS_imu p_inI.
  const Eigen::Matrix4d T_ItoC = T_BS_cam.inverse() * T_BS_imu;
  camera::CameraImuExtrinsics e;
  e.R_ItoC = nearest_rotation(T_ItoC.topLeftCorner<3, 3>());
  e.p_IinC = T_ItoC.topRightCorner<3, 1>();
  return e;
}

std::vector<ImuSample> parse_euroc_imu_csv(const std::string& text, ImuCsvStats& stats) {
  std::vector<ImuSample> samples;
  std::istringstream in(text);
  std::string raw;
  while (std::getline(in, raw)) {
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    ++stats.rows;
    auto sample = parse_imu_row(line);
    if (!sample) {
      ++stats.bad_rows;
      continue;
    }
    if (!samples.empty() && sample->stamp.sensor_ns <= samples.back().stamp.sensor_ns) ++stats.out_of_order;
    samples.push_back(*sample);
  }
  auto by_stamp = [](const ImuSample& a, const ImuSample& b) { return a.stamp.sensor_ns < b.stamp.sensor_ns; };
  std::stable_sort(samples.begin(), samples.end(), by_stamp);
  samples.erase(std::unique(samples.begin(), samples.end(),
                            [](const ImuSample& a, const ImuSample& b) { return a.stamp.sensor_ns == b.stamp.sensor_ns; }),
                samples.end());
  return samples;
}

}  // namespace licd::recording
