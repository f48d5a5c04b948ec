// lic-sim --fault: each fault is in the bytes the simulator puts on the wire, compared with the
// fault-free run of the same seed (same seed, same bytes everywhere else).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "licd/drivers/recording/recording_reader.hpp"
#include "licd/drivers/vlp16/wire.hpp"
#include "licd/drivers/xsens/mtdata2.hpp"
#include "licd/drivers/xsens/xbus.hpp"
#include "licd/sim/faults.hpp"
#include "licd/sim/outputs.hpp"
#include "licd/sim/streams.hpp"

namespace licd::sim {
namespace {

SimConfig short_config(double duration_s, bool camera, bool lidar) {
  SimConfig c;
  c.seed = 3;
  c.duration_s = duration_s;
  c.standstill_s = 0.5;
  c.camera = camera;
  c.lidar = lidar;
  c.camera_rate_hz = 5.0;
  c.world_options.texture.texel_size_m = 0.03;  // quicker world generation
  return c;
}

std::vector<WireEvent> run(SimConfig config, const std::vector<std::string>& faults, Simulation::Counts* counts = nullptr) {
  for (const std::string& f : faults) config.faults.push_back(parse_fault(f));
  const Scenario scenario = build_scenario(config);
  Simulation sim(scenario, {});
  std::vector<WireEvent> events;
  WireEvent e;
  std::int64_t last_arrival = 0;
  while (sim.next(e)) {
    EXPECT_GE(e.arrival_ns, last_arrival) << "events leave in arrival order";
    last_arrival = e.arrival_ns;
    events.push_back(e);
  }
  if (counts != nullptr) *counts = sim.counts();
  return events;
}

std::vector<const WireEvent*> of_kind(const std::vector<WireEvent>& events, WireEvent::Kind kind) {
  std::vector<const WireEvent*> out;
  for (const WireEvent& e : events) {
    if (e.kind == kind) out.push_back(&e);
  }
  return out;
}

// The MTData2 packets in a sequence of serial chunks, decoded with the project's decoder.
std::vector<xsens::MtData2Packet> decode_imu(const std::vector<WireEvent>& events) {
  xsens::XbusFramer framer;
  xsens::MtData2Decoder decoder;
  std::vector<xsens::MtData2Packet> packets;
  for (const WireEvent* e : of_kind(events, WireEvent::Kind::ImuBytes)) {
    framer.push(e->bytes);
    while (auto frame = framer.pull()) {
      xsens::MtData2Packet p;
      EXPECT_EQ(decoder.decode(frame->payload, p), xsens::DecodeError::None);
      packets.push_back(p);
    }
  }
  return packets;
}

double sample_tau(const xsens::MtData2Packet& p, const TimeBase& tb) {
  return static_cast<double>(*p.sample_time_fine - tb.imu_tick_origin) * 1e-4;
}

TEST(SimFaults, SpecsParseAndBadSpecsAreRefusedWithTheReason) {
  const Fault f = parse_fault("imu-gap@20+1.5");
  EXPECT_EQ(f.kind, FaultKind::ImuGap);
  EXPECT_DOUBLE_EQ(f.start_s, 20.0);
  EXPECT_DOUBLE_EQ(f.duration_s, 1.5);
  EXPECT_EQ(fault_spec(f), "imu-gap@20+1.5");
  for (const char* kind : {"camera-freeze", "camera-dark", "lidar-gap", "lidar-duplicate", "lidar-replay", "clock-step"}) {
    EXPECT_EQ(fault_name(parse_fault(std::string(kind) + "@1+2").kind), kind);
  }
  for (const char* bad : {"imu-gap", "imu-gap@20", "imu-gap@+1", "imu-gap@x+1", "imu-gap@20+0", "imu-gap@-1+1",
                          "lidar-flood@1+1", "imu-gap@1+1s", "@1+1"}) {
    EXPECT_THROW(parse_fault(bad), std::invalid_argument) << bad;
  }
  EXPECT_TRUE(f.active(20.0));
  EXPECT_TRUE(f.active(21.49));
  EXPECT_FALSE(f.active(21.5));
  EXPECT_FALSE(f.active(19.99));
}

TEST(SimFaults, ImuGapSilencesTheSerialBytesOfTheWindowOnly) {
  const SimConfig config = short_config(2.5, false, false);
  const TimeBase tb = build_scenario(config).time;
  Simulation::Counts counts;
  const auto clean = decode_imu(run(config, {}));
  const auto gapped = decode_imu(run(config, {"imu-gap@1+0.5"}, &counts));
  std::vector<std::uint32_t> expected;
  for (const auto& p : clean) {
    const double tau = sample_tau(p, tb);
    if (tau < 1.0 || tau >= 1.5) expected.push_back(*p.sample_time_fine);
  }
  ASSERT_GT(clean.size(), expected.size() + 90);  // 0.5 s at 200 Hz went missing
  std::vector<std::uint32_t> got;
  for (const auto& p : gapped) got.push_back(*p.sample_time_fine);
  EXPECT_EQ(got, expected);
  EXPECT_GE(counts.fault_dropped, 100U);
}

TEST(SimFaults, LidarGapAndDuplicateInTheDatagrams) {
  const SimConfig config = short_config(3.0, false, true);
  const auto clean_events = run(config, {});
  const auto data = of_kind(clean_events, WireEvent::Kind::LidarData);
  ASSERT_GT(data.size(), 1500U);
  auto in = [](const WireEvent* e, double t0, double t1) { return e->tau_s >= t0 && e->tau_s < t1; };

  // Gap: the window's packets and position packets are missing, the rest unchanged.
  const auto gap_events = run(config, {"lidar-gap@1+0.5"});
  std::vector<std::vector<std::uint8_t>> expected, got;
  for (const WireEvent* e : data) {
    if (!in(e, 1.0, 1.5)) expected.push_back(e->bytes);
  }
  for (const WireEvent* e : of_kind(gap_events, WireEvent::Kind::LidarData)) got.push_back(e->bytes);
  EXPECT_EQ(got, expected);
  EXPECT_LT(got.size() + 300, data.size());

  // Duplicate: every packet of the window twice in a row, the copy 20 us later.
  const auto dup_events = run(config, {"lidar-duplicate@1+0.5"});
  const auto dup = of_kind(dup_events, WireEvent::Kind::LidarData);
  std::size_t j = 0, doubled = 0;
  for (const WireEvent* e : data) {
    ASSERT_LT(j, dup.size());
    EXPECT_EQ(dup[j]->bytes, e->bytes);
    ++j;
    if (in(e, 1.0, 1.5)) {
      ASSERT_LT(j, dup.size());
      EXPECT_EQ(dup[j]->bytes, e->bytes);
      EXPECT_EQ(dup[j]->arrival_ns - dup[j - 1]->arrival_ns, kDuplicateDelay_ns);
      ++j;
      ++doubled;
    }
  }
  EXPECT_EQ(j, dup.size());
  EXPECT_GT(doubled, 300U);
}

TEST(SimFaults, LidarReplayInterleavesTheStreamOfFiveSecondsBefore) {
  const SimConfig config = short_config(6.5, false, true);
  const auto clean_events = run(config, {});
  const auto data = of_kind(clean_events, WireEvent::Kind::LidarData);
  const auto replay_events = run(config, {"lidar-replay@5.5+0.5"});
  const auto mixed = of_kind(replay_events, WireEvent::Kind::LidarData);
  // Every live packet is still there, in order; the extra ones are copies of the live stream
  // as it was kLidarReplayDelay_s earlier, arriving between the live packets.
  std::map<std::int64_t, const WireEvent*> by_arrival;
  for (const WireEvent* e : data) by_arrival[e->arrival_ns] = e;
  std::size_t live = 0, replayed = 0;
  for (const WireEvent* e : mixed) {
    if (live < data.size() && e->arrival_ns == data[live]->arrival_ns && e->bytes == data[live]->bytes) {
      ++live;
      continue;
    }
    const auto original = by_arrival.find(e->arrival_ns - seconds_to_nanoseconds(kLidarReplayDelay_s) - 7'000);
    ASSERT_NE(original, by_arrival.end()) << "an extra packet that is no older copy";
    EXPECT_EQ(original->second->bytes, e->bytes);
    EXPECT_GE(original->second->tau_s + kLidarReplayDelay_s, 5.5 - 1e-9);
    EXPECT_LT(original->second->tau_s + kLidarReplayDelay_s, 6.0);
    ++replayed;
  }
  EXPECT_EQ(live, data.size());
  EXPECT_NEAR(static_cast<double>(replayed), 0.5 * 1e6 / 1327.104, 5.0);  // a VLP-16's 0.5 s again
}

TEST(SimFaults, ClockStepMovesTheImuAndLidarClocksOnlyInTheWindow) {
  const SimConfig config = short_config(2.0, false, true);
  const TimeBase tb = build_scenario(config).time;
  const auto clean_events = run(config, {});
  const auto step_events = run(config, {"clock-step@1+0.5"});
  const auto clean_imu = decode_imu(clean_events);
  const auto step_imu = decode_imu(step_events);
  ASSERT_EQ(clean_imu.size(), step_imu.size());
  int stepped = 0;
  for (std::size_t i = 0; i < clean_imu.size(); ++i) {
    const double tau = sample_tau(clean_imu[i], tb);
    const std::uint32_t d = *step_imu[i].sample_time_fine - *clean_imu[i].sample_time_fine;
    EXPECT_EQ(d, tau >= 1.0 && tau < 1.5 ? 5000U : 0U) << tau;  // 0.5 s of 10 kHz ticks
    EXPECT_EQ(step_imu[i].acceleration, clean_imu[i].acceleration);
    stepped += d != 0 ? 1 : 0;
  }
  EXPECT_NEAR(stepped, 100, 2);
  const auto clean_lidar = of_kind(clean_events, WireEvent::Kind::LidarData);
  const auto step_lidar = of_kind(step_events, WireEvent::Kind::LidarData);
  ASSERT_EQ(clean_lidar.size(), step_lidar.size());
  for (std::size_t i = 0; i < clean_lidar.size(); ++i) {
    vlp16::RawDataPacket a, b;
    ASSERT_EQ(vlp16::parse_data_packet(clean_lidar[i]->bytes, a), vlp16::ParseStatus::Ok);
    ASSERT_EQ(vlp16::parse_data_packet(step_lidar[i]->bytes, b), vlp16::ParseStatus::Ok);
    const bool in_window = clean_lidar[i]->tau_s >= 1.0 && clean_lidar[i]->tau_s < 1.5;
    EXPECT_EQ(static_cast<std::int64_t>(b.timestamp_us) - a.timestamp_us, in_window ? 500'000 : 0);
    EXPECT_EQ(step_lidar[i]->arrival_ns, clean_lidar[i]->arrival_ns);  // host arrival unchanged
  }
}

double mean_gray(const GrayImage& image) {
  double sum = 0.0;
  for (const std::uint8_t px : *image.pixels) sum += px;
  return sum / static_cast<double>(image.pixels->size());
}

TEST(SimFaults, CameraFreezeRepeatsTheLastImageAndDarkDimsIt) {
  const SimConfig config = short_config(2.5, true, false);
  const auto clean = run(config, {});
  const auto frozen = run(config, {"camera-freeze@1+1"});
  const auto dark = run(config, {"camera-dark@1+1"});
  const auto c = of_kind(clean, WireEvent::Kind::CameraImage);
  const auto f = of_kind(frozen, WireEvent::Kind::CameraImage);
  const auto d = of_kind(dark, WireEvent::Kind::CameraImage);
  ASSERT_EQ(c.size(), f.size());
  ASSERT_EQ(c.size(), d.size());
  const std::vector<std::uint8_t>* last_before = nullptr;
  int repeated = 0, dimmed = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_EQ(f[i]->stamp_ns, c[i]->stamp_ns);  // the stamps keep advancing
    const bool in_window = c[i]->tau_s >= 1.0 && c[i]->tau_s < 2.0;
    if (!in_window) {
      EXPECT_EQ(*f[i]->image.pixels, *c[i]->image.pixels);
      EXPECT_EQ(*d[i]->image.pixels, *c[i]->image.pixels);
      if (c[i]->tau_s < 1.0) last_before = c[i]->image.pixels.get();
      continue;
    }
    ASSERT_NE(last_before, nullptr);
    EXPECT_EQ(*f[i]->image.pixels, *last_before);
    EXPECT_NE(*c[i]->image.pixels, *last_before);  // the camera moved meanwhile
    ++repeated;
    EXPECT_LT(mean_gray(d[i]->image), mean_gray(c[i]->image) / 20.0);
    EXPECT_EQ(d[i]->image.pixels->at(1000), c[i]->image.pixels->at(1000) / 32);
    ++dimmed;
  }
  EXPECT_EQ(repeated, 5);
  EXPECT_EQ(dimmed, 5);
}

TEST(SimFaults, RecordingCarriesTheFaultInItsFiles) {
  std::random_device rd;
  const auto dir = std::filesystem::temp_directory_path() / ("licd-sim-fault-" + std::to_string(rd()));
  SimConfig config = short_config(2.0, false, false);
  config.faults.push_back(parse_fault("imu-gap@1+0.5"));
  const Scenario scenario = build_scenario(config);
  const RunSummary summary = write_recording(scenario, dir);
  EXPECT_EQ(summary.write_rejected, 0U);
  recording::RecordingReader reader(dir);
  xsens::XbusFramer framer;
  xsens::MtData2Decoder decoder;
  int samples = 0;
  double max_gap = 0.0, last_tau = -1.0;
  while (auto ev = reader.next()) {
    if (ev->kind != recording::Event::ImuSerial) continue;
    framer.push(ev->bytes);
    while (auto frame = framer.pull()) {
      xsens::MtData2Packet p;
      ASSERT_EQ(decoder.decode(frame->payload, p), xsens::DecodeError::None);
      const double tau = sample_tau(p, scenario.time);
      if (last_tau >= 0.0) max_gap = std::max(max_gap, tau - last_tau);
      last_tau = tau;
      ++samples;
    }
  }
  EXPECT_EQ(reader.stats().errors.size(), 0U);
  EXPECT_NEAR(max_gap, 0.505, 0.006);  // 0.5 s without samples, 5 ms sample period
  EXPECT_NEAR(samples, 2.0 * 200 + 1 - 100, 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace licd::sim
