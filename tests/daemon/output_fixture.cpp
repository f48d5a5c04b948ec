// licd_output_fixture: produces bytes with licd's encoders for the third-party decoder tests
// (node-mavlink, canmatrix) and the lic-subscribe loopback test.
//   licd_output_fixture mavlink            JSON lines: frame hex + the fields that were encoded
//   licd_output_fixture can [fd]           JSON lines: CAN frames + the physical values encoded
//   licd_output_fixture udp HOST PORT N [json | signed=KEYFILE | forged=KEYFILE]
//                                          sends N poses, 2 ms apart (binary by default;
//                                          signed: HMAC trailer; forged: signed, then altered)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "licd/daemon/mavlink_odometry.hpp"
#include "licd/daemon/pose_auth.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/udp_sender.hpp"
#include "pose_fixtures.hpp"

#ifdef LICD_FIXTURE_HAS_CAN
#include "licd/daemon/can_encoder.hpp"
#endif

namespace {
using namespace licd::daemon;

std::string hex(const std::vector<std::uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (std::uint8_t b : bytes) {
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

template <typename Range>
std::string array(const Range& values) {
  std::string out = "[";
  for (auto v : values) {
    if (out.size() > 1) out.push_back(',');
    out.append(num(static_cast<double>(v)));
  }
  out.push_back(']');
  return out;
}

std::vector<PoseRecord> poses() {
  std::vector<PoseRecord> out;
  out.push_back(test::sample_pose(1));
  PoseRecord init = test::sample_pose(2);
  init.status = TrackingStatus::kInitializing;  // quality 0: the payload gets truncated
  init.cause = HealthCause::kWaitingForInit;
  init.reset_counter = 0;
  out.push_back(init);
  PoseRecord lost = test::sample_pose(3);
  lost.status = TrackingStatus::kLost;
  lost.reset_counter = 4;
  lost.cause = HealthCause::kSensorSilent;
  lost.cause_sensors = kSensorImu;
  lost.cov_v_IinG.fill(std::nan(""));
  out.push_back(lost);
  PoseRecord far = test::sample_pose(4);
  far.p_IinG = {-2500.25, 1234.5, -80.0};
  set_q_ItoG(far, Eigen::Quaterniond(Eigen::AngleAxisd(-2.5, Eigen::Vector3d::UnitZ())));
  far.v_IinG = {-20.0, 7.5, -1.25};
  far.status = TrackingStatus::kDegraded;
  far.sensors = kSensorImu | kSensorCamera;
  out.push_back(far);
  return out;
}

int mavlink() {
  MavlinkFramer framer(42, 197);
  for (const PoseRecord& r : poses()) {
    const MavlinkOdometry m = odometry_from_pose(r);
    const std::uint8_t seq = framer.next_sequence();
    const auto bytes = frame_odometry(framer, r);
    std::printf(
        "{\"hex\":\"%s\",\"sysid\":42,\"compid\":197,\"seq\":%u,\"expected\":{\"time_usec\":\"%llu\","
        "\"x\":%s,\"y\":%s,\"z\":%s,\"q\":%s,\"vx\":%s,\"vy\":%s,\"vz\":%s,\"rollspeed\":%s,"
        "\"pitchspeed\":%s,\"yawspeed\":%s,\"pose_covariance\":%s,\"velocity_covariance\":%s,"
        "\"frame_id\":%u,\"child_frame_id\":%u,\"reset_counter\":%u,\"estimator_type\":%u,"
        "\"quality\":%d}}\n",
        hex(bytes).c_str(), seq, static_cast<unsigned long long>(m.time_usec), num(m.x).c_str(),
        num(m.y).c_str(), num(m.z).c_str(), array(m.q).c_str(), num(m.vx).c_str(), num(m.vy).c_str(),
        num(m.vz).c_str(), num(m.rollspeed).c_str(), num(m.pitchspeed).c_str(), num(m.yawspeed).c_str(),
        array(m.pose_covariance).c_str(), array(m.velocity_covariance).c_str(), m.frame_id,
        m.child_frame_id, m.reset_counter, m.estimator_type, m.quality);
  }
  return 0;
}

#ifdef LICD_FIXTURE_HAS_CAN
const CanMessageSpec& spec_of(std::uint32_t id) {
  for (const auto& m : can_classic_messages())
    if (m.id == id) return m;
  return can_fd_message();
}

// Five rounds so that the alive counters wrap (0..14).
int can(bool fd) {
  CanEncoder encoder({.fd = fd});
  for (int round = 0; round < 5; ++round) {
    for (const PoseRecord& r : poses()) {
      const CanPhysicalValues values = can_physical_values(r, fd);
      for (const CanFrame& f : encoder.encode(r)) {
        std::printf("{\"id\":%u,\"fd\":%s,\"data\":\"%s\",\"signals\":{", f.id, f.fd ? "true" : "false",
                    hex(std::vector<std::uint8_t>(f.data.begin(), f.data.begin() + f.length)).c_str());
        bool first = true;
        for (const CanSignalSpec& sig : spec_of(f.id).signals) {
          std::printf("%s\"%s\":%s", first ? "" : ",", std::string(sig.name).c_str(),
                      num(values.at(std::string(sig.name))).c_str());
          first = false;
        }
        std::printf("}}\n");
      }
    }
  }
  return 0;
}
#endif

int udp(const std::string& host, int port, int count, const std::string& format) {
  UdpDestination d;
  d.host = host;
  d.port = static_cast<std::uint16_t>(port);
  UdpSender sender({d});
  const bool json = format == "json";
  const bool forged = format.rfind("forged=", 0) == 0;
  std::optional<PoseAuthKey> key;
  if (forged || format.rfind("signed=", 0) == 0) {
    std::string error;
    key = load_pose_auth_key(format.substr(format.find('=') + 1), error);
    if (!key) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 2;
    }
  }
  for (int i = 0; i < count; ++i) {
    const PoseRecord r = test::sample_pose(static_cast<std::uint32_t>(100 + i));
    if (json) {
      const std::string line = encode_pose_json(r);
      sender.send({reinterpret_cast<const std::uint8_t*>(line.data()), line.size()});
    } else {
      std::vector<std::uint8_t> bytes = encode_pose_datagram(r);
      if (key) append_pose_auth(bytes, *key);
      if (forged) bytes[40] ^= 0x01;  // the position changed after signing
      sender.send(bytes);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return sender.counters()[0].sent == static_cast<std::uint64_t>(count) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "mavlink") return mavlink();
#ifdef LICD_FIXTURE_HAS_CAN
  if (mode == "can") return can(argc > 2 && std::string(argv[2]) == "fd");
#endif
  if (mode == "udp" && argc >= 5) {
    return udp(argv[2], std::stoi(argv[3]), std::stoi(argv[4]), argc > 5 ? argv[5] : "binary");
  }
  std::fprintf(stderr,
               "usage: licd_output_fixture mavlink | can [fd] | udp HOST PORT N [json|signed=KEY|forged=KEY]\n");
  return 2;
}
