#include "licd/sim/faults.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace licd::sim {
namespace {

constexpr std::array<std::pair<FaultKind, std::string_view>, 7> kNames{{
    {FaultKind::ImuGap, "imu-gap"},
    {FaultKind::CameraFreeze, "camera-freeze"},
    {FaultKind::CameraDark, "camera-dark"},
    {FaultKind::LidarGap, "lidar-gap"},
    {FaultKind::LidarDuplicate, "lidar-duplicate"},
    {FaultKind::LidarReplay, "lidar-replay"},
    {FaultKind::ClockStep, "clock-step"},
}};

double parse_seconds(std::string_view text, std::string_view spec, const char* what) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument("--fault " + std::string(spec) + ": " + what + " must be a non-negative number of seconds");
  }
  return value;
}

}  // namespace

std::string fault_name(FaultKind kind) {
  for (const auto& [k, name] : kNames) {
    if (k == kind) return std::string(name);
  }
  return "unknown";
}

std::string fault_spec(const Fault& fault) {
  auto number = [](double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  };
  return fault_name(fault.kind) + "@" + number(fault.start_s) + "+" + number(fault.duration_s);
}

Fault parse_fault(std::string_view spec) {
  const auto at = spec.find('@');
  const auto plus = spec.find('+', at == std::string_view::npos ? 0 : at);
  if (at == std::string_view::npos || plus == std::string_view::npos) {
    throw std::invalid_argument("--fault " + std::string(spec) + ": expected KIND@START+DURATION, e.g. imu-gap@20+1");
  }
  Fault f;
  const std::string_view kind = spec.substr(0, at);
  bool known = false;
  for (const auto& [k, name] : kNames) {
    if (name == kind) {
      f.kind = k;
      known = true;
    }
  }
  if (!known) {
    std::string list;
    for (const auto& entry : kNames) list += (list.empty() ? "" : ", ") + std::string(entry.second);
    throw std::invalid_argument("--fault " + std::string(spec) + ": unknown kind '" + std::string(kind) + "' (" + list + ")");
  }
  f.start_s = parse_seconds(spec.substr(at + 1, plus - at - 1), spec, "START");
  f.duration_s = parse_seconds(spec.substr(plus + 1), spec, "DURATION");
  if (f.duration_s <= 0.0) throw std::invalid_argument("--fault " + std::string(spec) + ": DURATION must be positive");
  return f;
}

bool fault_active(const std::vector<Fault>& faults, FaultKind kind, double tau_s) {
  for (const Fault& f : faults) {
    if (f.kind == kind && f.active(tau_s)) return true;
  }
  return false;
}

}  // namespace licd::sim
