// MAVLink framing, parsing, signing and messages (mavlink_wire.hpp, mavlink_messages.hpp):
// the message table against a copy of the mavlink/mavlink XML definitions
// (tests/daemon/data/mavlink_messages.xml), frames through the parser, damaged and hostile input.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <regex>
#include <sstream>

#include "licd/daemon/mavlink_messages.hpp"
#include "licd/daemon/mavlink_odometry.hpp"
#include "licd/daemon/mavlink_wire.hpp"
#include "licd/daemon/wire.hpp"
#include "pose_fixtures.hpp"

namespace fs = std::filesystem;
using namespace licd::daemon;

namespace {

// --- the XML definitions ---------------------------------------------------------------------

struct XmlField {
  std::string type;  // base type: "uint8_t", "float", ...
  std::string name;
  std::size_t array = 0;  // 0: a scalar
  bool extension = false;
  std::size_t type_size() const {
    if (type == "uint64_t" || type == "int64_t" || type == "double") return 8;
    if (type == "uint32_t" || type == "int32_t" || type == "float") return 4;
    if (type == "uint16_t" || type == "int16_t") return 2;
    return 1;
  }
  std::size_t size() const { return type_size() * std::max<std::size_t>(array, 1); }
};

struct XmlMessage {
  std::uint32_t id = 0;
  std::string name;
  std::vector<XmlField> fields;  // in wire order: base fields sorted by type size (stable), then extensions
};

std::vector<XmlMessage> read_definitions() {
  std::ifstream in(std::string(LICD_SOURCE_DIR) + "/tests/daemon/data/mavlink_messages.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xml = ss.str();
  std::vector<XmlMessage> out;
  const std::regex message_re(R"re(<message id="(\d+)" name="(\w+)">([\s\S]*?)</message>)re");
  const std::regex field_re(R"re(<field type="([\w]+)(?:\[(\d+)\])?" name="(\w+)"|<extensions/>)re");
  for (auto m = std::sregex_iterator(xml.begin(), xml.end(), message_re); m != std::sregex_iterator(); ++m) {
    XmlMessage msg;
    msg.id = static_cast<std::uint32_t>(std::stoul((*m)[1]));
    msg.name = (*m)[2];
    const std::string body = (*m)[3];
    bool extension = false;
    std::vector<XmlField> base, extensions;
    for (auto f = std::sregex_iterator(body.begin(), body.end(), field_re); f != std::sregex_iterator(); ++f) {
      if ((*f)[0] == "<extensions/>") {
        extension = true;
        continue;
      }
      XmlField field;
      field.type = (*f)[1] == "uint8_t_mavlink_version" ? "uint8_t" : std::string((*f)[1]);
      field.array = (*f)[2].matched ? std::stoul((*f)[2]) : 0;
      field.name = (*f)[3];
      field.extension = extension;
      (extension ? extensions : base).push_back(field);
    }
    std::stable_sort(base.begin(), base.end(), [](const XmlField& a, const XmlField& b) { return a.type_size() > b.type_size(); });
    msg.fields = base;
    msg.fields.insert(msg.fields.end(), extensions.begin(), extensions.end());
    out.push_back(msg);
  }
  return out;
}

// MAVLink's CRC_EXTRA: CRC over "NAME " and, per base field in wire order, "type name " and the
// array length byte (pymavlink's message_checksum).
std::uint8_t crc_extra_of(const XmlMessage& m) {
  auto add = [](std::uint16_t crc, const std::string& s) {
    return mavlink_crc({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}, crc);
  };
  std::uint16_t crc = add(0xFFFF, m.name + " ");
  for (const XmlField& f : m.fields) {
    if (f.extension) continue;
    crc = add(crc, f.type + " " + f.name + " ");
    if (f.array > 0) {
      const auto n = static_cast<std::uint8_t>(f.array);
      crc = mavlink_crc(std::span(&n, 1), crc);
    }
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

std::size_t offset_of(const XmlMessage& m, const std::string& field) {
  std::size_t at = 0;
  for (const XmlField& f : m.fields) {
    if (f.name == field) return at;
    at += f.size();
  }
  ADD_FAILURE() << m.name << " has no field " << field;
  return 0;
}

const XmlMessage& definition(const std::vector<XmlMessage>& defs, const std::string& name) {
  const auto it = std::find_if(defs.begin(), defs.end(), [&](const XmlMessage& m) { return m.name == name; });
  if (it == defs.end()) throw std::runtime_error("no definition of " + name);
  return *it;
}

template <typename T>
T read_at(const std::vector<std::uint8_t>& payload, std::size_t at) {
  std::vector<std::uint8_t> padded(payload);
  padded.resize(std::max(padded.size(), at + sizeof(T)), 0);
  return licd::daemon::wire::Reader(std::span(padded).subspan(at)).get<T>();
}

// --- frames ----------------------------------------------------------------------------------

std::vector<MavlinkMessage> parse_all(MavlinkParser& parser, const std::vector<std::uint8_t>& bytes) {
  std::vector<MavlinkMessage> out;
  parser.feed(bytes, [&out](const MavlinkMessage& m) { out.push_back(m); });
  return out;
}

std::vector<std::uint8_t> heartbeat_frame(MavlinkFramer& framer, std::uint8_t status = kMavStateActive) {
  MavlinkHeartbeat h;
  h.system_status = status;
  return framer.frame(*find_mavlink_message(kMavlinkHeartbeatId), encode_heartbeat(h));
}

// A MAVLink 1 frame, written out by hand (the layout of the v1 spec).
std::vector<std::uint8_t> v1_frame(std::uint8_t id, const std::vector<std::uint8_t>& payload, std::uint8_t crc_extra) {
  std::vector<std::uint8_t> f;
  f.reserve(8 + payload.size());
  for (std::uint8_t b : {kMavlinkV1Magic, static_cast<std::uint8_t>(payload.size()), std::uint8_t{9}, std::uint8_t{1},
                         std::uint8_t{1}, id})
    f.push_back(b);
  for (std::uint8_t b : payload) f.push_back(b);  // (insert() trips g++ 12's -Warray-bounds here)
  std::uint16_t crc = mavlink_crc(std::span(f).subspan(1));
  crc = mavlink_crc(std::span(&crc_extra, 1), crc);
  f.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  return f;
}

}  // namespace

TEST(MavlinkTable, CrcExtraAndLengthsMatchTheXmlDefinitions) {
  const auto defs = read_definitions();
  ASSERT_EQ(defs.size(), mavlink_message_table().size()) << "one definition per message licd knows";
  for (const MavlinkMessageInfo& info : mavlink_message_table()) {
    const XmlMessage& m = definition(defs, info.name);
    EXPECT_EQ(m.id, info.id) << info.name;
    EXPECT_EQ(crc_extra_of(m), info.crc_extra) << info.name;
    std::size_t base = 0, all = 0;
    for (const XmlField& f : m.fields) {
      all += f.size();
      if (!f.extension) base += f.size();
    }
    EXPECT_EQ(base, info.base_length) << info.name;
    EXPECT_EQ(all, info.max_length) << info.name;
  }
  EXPECT_EQ(crc_extra_of(definition(defs, "ODOMETRY")), kMavlinkOdometryCrcExtra);
}

TEST(MavlinkTable, EncodersPutEveryFieldWhereTheXmlSays) {
  const auto defs = read_definitions();
  MavlinkHeartbeat h{.type = 18, .autopilot = 8, .base_mode = 0x51, .custom_mode = 0xA1B2C3D4, .system_status = 5,
                     .mavlink_version = 3};
  const auto hb = encode_heartbeat(h);
  const XmlMessage& H = definition(defs, "HEARTBEAT");
  EXPECT_EQ(read_at<std::uint32_t>(hb, offset_of(H, "custom_mode")), 0xA1B2C3D4u);
  EXPECT_EQ(read_at<std::uint8_t>(hb, offset_of(H, "type")), 18);
  EXPECT_EQ(read_at<std::uint8_t>(hb, offset_of(H, "autopilot")), 8);
  EXPECT_EQ(read_at<std::uint8_t>(hb, offset_of(H, "base_mode")), 0x51);
  EXPECT_EQ(read_at<std::uint8_t>(hb, offset_of(H, "system_status")), 5);
  EXPECT_EQ(read_at<std::uint8_t>(hb, offset_of(H, "mavlink_version")), 3);

  const auto ts = encode_timesync({.tc1 = -7, .ts1 = 123456789012345, .target_system = 4, .target_component = 9});
  const XmlMessage& T = definition(defs, "TIMESYNC");
  EXPECT_EQ(read_at<std::int64_t>(ts, offset_of(T, "tc1")), -7);
  EXPECT_EQ(read_at<std::int64_t>(ts, offset_of(T, "ts1")), 123456789012345);
  EXPECT_EQ(read_at<std::uint8_t>(ts, offset_of(T, "target_system")), 4);
  EXPECT_EQ(read_at<std::uint8_t>(ts, offset_of(T, "target_component")), 9);

  MavlinkVisionPosition vp;
  vp.usec = 99;
  vp.yaw = 1.5f;
  vp.z = -2.f;
  vp.covariance[0] = 0.25f;
  vp.covariance[20] = 0.5f;
  vp.reset_counter = 7;
  const auto vpe = encode_vision_position(vp);
  const XmlMessage& P = definition(defs, "VISION_POSITION_ESTIMATE");
  EXPECT_EQ(vpe.size(), find_mavlink_message(kMavlinkVisionPositionEstimateId)->max_length);
  EXPECT_EQ(read_at<std::uint64_t>(vpe, offset_of(P, "usec")), 99u);
  EXPECT_EQ(read_at<float>(vpe, offset_of(P, "z")), -2.f);
  EXPECT_EQ(read_at<float>(vpe, offset_of(P, "yaw")), 1.5f);
  EXPECT_EQ(read_at<float>(vpe, offset_of(P, "covariance")), 0.25f);
  EXPECT_EQ(read_at<float>(vpe, offset_of(P, "covariance") + 80), 0.5f);
  EXPECT_EQ(read_at<std::uint8_t>(vpe, offset_of(P, "reset_counter")), 7);

  MavlinkVisionSpeed vs;
  vs.y = 3.f;
  vs.covariance[8] = 0.125f;
  vs.reset_counter = 2;
  const auto vse = encode_vision_speed(vs);
  const XmlMessage& S = definition(defs, "VISION_SPEED_ESTIMATE");
  EXPECT_EQ(read_at<float>(vse, offset_of(S, "y")), 3.f);
  EXPECT_EQ(read_at<float>(vse, offset_of(S, "covariance") + 32), 0.125f);
  EXPECT_EQ(read_at<std::uint8_t>(vse, offset_of(S, "reset_counter")), 2);

  const auto st = encode_statustext({.severity = 2, .text = "EKF2 IMU0 fusing"});
  const XmlMessage& X = definition(defs, "STATUSTEXT");
  EXPECT_EQ(read_at<std::uint8_t>(st, offset_of(X, "severity")), 2);
  EXPECT_EQ(std::memcmp(st.data() + offset_of(X, "text"), "EKF2 IMU0 fusing", 16), 0);
}

TEST(MavlinkParser, DeliversWhatTheFramerFramed) {
  MavlinkFramer framer(3, 197);
  MavlinkParser parser;
  std::vector<std::uint8_t> bytes = heartbeat_frame(framer);
  const auto ts = framer.frame(*find_mavlink_message(kMavlinkTimesyncId), encode_timesync({.tc1 = 0, .ts1 = 42}));
  bytes.insert(bytes.end(), ts.begin(), ts.end());
  const auto got = parse_all(parser, bytes);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].system_id, 3);
  EXPECT_EQ(got[0].component_id, 197);
  EXPECT_EQ(got[0].sequence, 0);
  EXPECT_EQ(got[1].sequence, 1);
  EXPECT_EQ(decode_heartbeat(got[0])->system_status, kMavStateActive);
  EXPECT_EQ(decode_heartbeat(got[0])->type, kMavTypeOnboardController);
  EXPECT_EQ(decode_timesync(got[1])->ts1, 42);
  EXPECT_EQ(decode_timesync(got[1])->tc1, 0);  // truncated on the wire, zero-filled again
  EXPECT_LT(got[1].length, 18);
  EXPECT_EQ(parser.counters().messages, 2u);
}

TEST(MavlinkParser, FramesSplitAtEveryByteStillParse) {
  MavlinkFramer framer(1, 1);
  const auto frame = heartbeat_frame(framer);
  MavlinkParser parser;
  int delivered = 0;
  for (std::uint8_t b : frame) parser.feed(std::span(&b, 1), [&](const MavlinkMessage&) { ++delivered; });
  EXPECT_EQ(delivered, 1);
}

TEST(MavlinkParser, ResynchronizesAfterGarbageAndCorruptFrames) {
  MavlinkFramer framer(1, 1);
  std::vector<std::uint8_t> bytes{0x00, 0x13, kMavlinkV2Magic, 0x05};  // noise with a false start
  auto corrupt = heartbeat_frame(framer);
  corrupt[12] ^= 0x40;  // payload bit flip: CRC fails
  bytes.insert(bytes.end(), corrupt.begin(), corrupt.end());
  const auto good = heartbeat_frame(framer, kMavStateCritical);
  bytes.insert(bytes.end(), good.begin(), good.end());
  MavlinkParser parser;
  const auto got = parse_all(parser, bytes);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(decode_heartbeat(got[0])->system_status, kMavStateCritical);
  EXPECT_GE(parser.counters().crc_errors, 1u);
  EXPECT_GT(parser.counters().discarded_bytes, 0u);
}

TEST(MavlinkParser, ParsesMavlink1AndIgnoresUnknownMessagesByLength) {
  std::vector<std::uint8_t> payload(9, 0);
  payload[4] = 2;   // type: quadrotor
  payload[5] = 12;  // autopilot: PX4
  payload[7] = kMavStateActive;
  auto bytes = v1_frame(0, payload, 50);
  const auto unknown = v1_frame(30, std::vector<std::uint8_t>(28, 0xFD), 39);  // ATTITUDE, full of magic bytes
  bytes.insert(bytes.begin(), unknown.begin(), unknown.end());
  MavlinkParser parser;
  const auto got = parse_all(parser, bytes);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 1);
  EXPECT_EQ(decode_heartbeat(got[0])->autopilot, 12);
  EXPECT_EQ(parser.counters().ignored, 1u);
  EXPECT_EQ(parser.counters().crc_errors, 0u);
}

TEST(MavlinkParser, RejectsAMavlink1FrameOfTheWrongLength) {
  MavlinkParser parser;
  EXPECT_TRUE(parse_all(parser, v1_frame(0, std::vector<std::uint8_t>(8, 0), 50)).empty());
  EXPECT_EQ(parser.counters().length_errors, 1u);
}

TEST(MavlinkSigning, SignedFramesAreCheckedReplaysAndStrangersRejected) {
  MavlinkSecretKey key{}, other{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(i * 7 + 1);
  other.fill(0x55);
  MavlinkFramer framer(1, 1);
  framer.enable_signing(key, 2);
  const auto a = heartbeat_frame(framer);
  const auto b = heartbeat_frame(framer);
  ASSERT_EQ(a[2] & kMavlinkIncompatSigned, kMavlinkIncompatSigned);
  ASSERT_EQ(a.size(), 12u + 9u + 13u);
  EXPECT_EQ(a[a.size() - 13], 2);  // link id

  MavlinkParser with_key(key);
  EXPECT_EQ(parse_all(with_key, a).size(), 1u);
  EXPECT_EQ(parse_all(with_key, b).size(), 1u);
  EXPECT_TRUE(parse_all(with_key, a).empty()) << "a replayed frame";
  EXPECT_EQ(with_key.counters().replayed, 1u);

  MavlinkParser stranger(other);
  EXPECT_TRUE(parse_all(stranger, a).empty());
  EXPECT_EQ(stranger.counters().bad_signatures, 1u);

  MavlinkFramer unsigned_framer(1, 1);
  EXPECT_TRUE(parse_all(with_key, heartbeat_frame(unsigned_framer)).empty());
  EXPECT_EQ(with_key.counters().unsigned_rejected, 1u);

  MavlinkParser no_key;  // signing not required: signed frames still parse (CRC checked)
  EXPECT_EQ(parse_all(no_key, a).size(), 1u);
}

TEST(MavlinkSigning, SignatureIsSha256OfKeyAndFrameFirst48Bits) {
  // Known answer from another implementation: (head -c 32 /dev/zero; printf abc) | sha256sum.
  MavlinkSecretKey zero{};
  const std::vector<std::uint8_t> abc{'a', 'b', 'c'};
  const auto s = mavlink_signature(zero, abc);
  std::ostringstream hex;
  for (auto b : s) hex << std::hex << std::setw(2) << std::setfill('0') << static_cast<int>(b);
  EXPECT_EQ(hex.str(), "365aa7d8f7f9");
}

TEST(MavlinkSigning, KeyFileMustBePrivate) {
  const fs::path dir = fs::temp_directory_path() / ("licd_mavlink_key_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "key";
  std::ofstream(file) << std::string(64, 'a') << "\n";
  std::string error;
  ::chmod(file.c_str(), 0644);
  EXPECT_FALSE(read_mavlink_key_file(file.string(), error));
  EXPECT_NE(error.find("chmod 600"), std::string::npos) << error;
  ::chmod(file.c_str(), 0600);
  const auto key = read_mavlink_key_file(file.string(), error);
  ASSERT_TRUE(key) << error;
  EXPECT_EQ((*key)[0], 0xAA);
  std::ofstream(file) << "not a key";
  EXPECT_FALSE(read_mavlink_key_file(file.string(), error));
  EXPECT_FALSE(read_mavlink_key_file((dir / "absent").string(), error));
  fs::remove_all(dir);
}

TEST(MavlinkVision, EstimatesAreThePoseInLocalFrd) {
  // sample_pose: yaw 0.7, pitch -0.2, roll 0.1 (ZYX) in licd's z-up frames; FRD flips the sign
  // of rotations about y and z (D R D with D = diag(1, -1, -1)).
  const PoseRecord pose = test::sample_pose();
  const MavlinkVisionPosition p = vision_position_from_pose(pose);
  EXPECT_EQ(p.usec, static_cast<std::uint64_t>(pose.monotonic_ns / 1000));
  EXPECT_FLOAT_EQ(p.x, 12.5f);
  EXPECT_FLOAT_EQ(p.y, 3.25f);
  EXPECT_FLOAT_EQ(p.z, -1.75f);
  EXPECT_NEAR(p.roll, 0.1, 1e-6);
  EXPECT_NEAR(p.pitch, 0.2, 1e-6);
  EXPECT_NEAR(p.yaw, -0.7, 1e-6);
  EXPECT_EQ(p.reset_counter, 3);
  const MavlinkOdometry o = odometry_from_pose(pose);
  for (std::size_t i = 0; i < 21; ++i) EXPECT_EQ(p.covariance[i], o.pose_covariance[i]) << i;

  const MavlinkVisionSpeed v = vision_speed_from_pose(pose);
  EXPECT_FLOAT_EQ(v.x, 4.0f);  // LOCAL_FRD, not the body frame
  EXPECT_FLOAT_EQ(v.y, 0.5f);
  EXPECT_FLOAT_EQ(v.z, -0.25f);
  EXPECT_FLOAT_EQ(v.covariance[0], 0.04f);
  EXPECT_FLOAT_EQ(v.covariance[1], -0.001f);
  EXPECT_FLOAT_EQ(v.covariance[4], 0.09f);
  EXPECT_FLOAT_EQ(v.covariance[8], 0.16f);

  PoseRecord unknown = pose;
  unknown.cov_v_IinG[0] = std::nan("");
  EXPECT_TRUE(std::isnan(vision_speed_from_pose(unknown).covariance[0]));

  MavlinkFramer framer(1, 197);
  MavlinkParser parser;
  auto bytes = frame_vision_position(framer, pose);
  const auto speed = frame_vision_speed(framer, pose);
  bytes.insert(bytes.end(), speed.begin(), speed.end());
  const auto got = parse_all(parser, bytes);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, kMavlinkVisionPositionEstimateId);
  EXPECT_EQ(got[1].id, kMavlinkVisionSpeedEstimateId);
}
