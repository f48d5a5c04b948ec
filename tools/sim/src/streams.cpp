#include "licd/sim/streams.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>

#include "licd/drivers/vlp16/wire.hpp"
#include "licd/drivers/xsens/mtdata2.hpp"
#include "licd/core/so3.hpp"
#include "licd/sim/random.hpp"

namespace licd::sim {
namespace {

// Exponential transport jitter plus rare stalls (scheduler, USB, switch buffers).
std::int64_t draw_jitter_ns(Rng& rng, double mean_ns, double stall_probability, double stall_max_ns) {
  double j = -mean_ns * std::log(1.0 - rng.uniform());
  if (rng.uniform() < stall_probability) j += rng.uniform(0.2, 1.0) * stall_max_ns;
  return static_cast<std::int64_t>(j);
}

// Days since 1970-01-01 to civil date (Howard Hinnant's algorithm).
void civil_from_days(std::int64_t z, int& y, int& m, int& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<int>(yoe) + static_cast<int>(era) * 400 + (m <= 2 ? 1 : 0);
}

}  // namespace

std::string gprmc_sentence(std::int64_t utc_ns) {
  const std::int64_t seconds = utc_ns / kNanosecondsPerSecond;
  const std::int64_t days = seconds / 86400;
  const std::int64_t sod = seconds % 86400;
  int y = 0, m = 0, d = 0;
  civil_from_days(days, y, m, d);
  char body[96];
  std::snprintf(body, sizeof body, "GPRMC,%02d%02d%02d,A,4807.0380,N,01131.0000,E,000.0,000.0,%02d%02d%02d,003.1,E,D",
                static_cast<int>(sod / 3600), static_cast<int>(sod / 60 % 60), static_cast<int>(sod % 60), d, m, y % 100);
  unsigned checksum = 0;
  for (const char* c = body; *c != '\0'; ++c) checksum ^= static_cast<unsigned char>(*c);
  char sentence[112];
  std::snprintf(sentence, sizeof sentence, "$%s*%02X\r\n", body, checksum);
  return sentence;
}

class Simulation::Stream {
 public:
  virtual ~Stream() = default;
  // Arrival of the next event, nullopt at the end.
  virtual std::optional<std::int64_t> peek() = 0;
  virtual void pop(WireEvent& event, Counts& counts) = 0;
};

// A stream that synthesizes its events in batches (a sample's chunks, a packet's rotation).
class Simulation::QueuedStream : public Stream {
 public:
  std::optional<std::int64_t> peek() final {
    if (pending_.empty()) generate();
    if (pending_.empty()) return std::nullopt;
    return pending_.front().arrival_ns;
  }

 protected:
  virtual void generate() = 0;  // appends the next batch to pending_, nothing at the end
  WireEvent take() {
    WireEvent event = std::move(pending_.front());
    pending_.pop_front();
    return event;
  }
  std::deque<WireEvent> pending_;
};

class Simulation::ImuStream final : public QueuedStream {
 public:
  ImuStream(const Scenario& s, TruthSink truth)
      : s_(s), truth_(std::move(truth)),
        synth_(s.motion.spline, s.config.imu_rate_hz, s.config.imu_noise, derive_seed(s.config.seed, "imu-noise")),
        rng_(derive_seed(s.config.seed, "imu-arrival")) {}

  void pop(WireEvent& event, Counts& counts) override {
    event = take();
    ++counts.imu_chunks;
    if (ends_sample_.front()) ++counts.imu_samples;
    ends_sample_.pop_front();
  }

 private:
  // The synthesized sample, or with --imu-csv the real one at its real time (its truth: the
  // spline's state; biases unknown, written as zero).
  std::optional<ImuTruthSample> next_sample() {
    if (!s_.real_imu) {
      ImuTruthSample sample = synth_.next();
      if (sample.t > s_.motion.duration_s + 1e-9) return std::nullopt;
      return sample;
    }
    if (real_index_ >= s_.real_imu->samples.size()) return std::nullopt;
    const RealImuSample& real = s_.real_imu->samples[real_index_++];
    ImuTruthSample sample;
    sample.t = real.tau_s;
    sample.state = s_.motion.spline.state(real.tau_s);
    sample.w_m = real.w_m;
    sample.a_m = real.a_m;
    return sample;
  }

  void generate() override {
    if (done_) return;
    const std::optional<ImuTruthSample> next = next_sample();
    if (!next) {
      done_ = true;
      return;
    }
    const ImuTruthSample& sample = *next;
    const std::int64_t t_ns = s_.time.host_ns(sample.t);
    if (truth_) truth_(t_ns, sample);
    xsens::MtData2Packet packet;
    packet.packet_counter = static_cast<std::uint16_t>(counter_++);
    // clock-step: the IMU's own clock (10 kHz SampleTimeFine) jumps; arrival is host time.
    const double clock_s = sample.t + (fault_active(s_.config.faults, FaultKind::ClockStep, sample.t) ? kClockStep_s : 0.0);
    const auto ticks = static_cast<std::uint64_t>(std::llround(clock_s * 1e4));
    packet.sample_time_fine = static_cast<std::uint32_t>(s_.time.imu_tick_origin + ticks);  // wraps at 2^32
    packet.acceleration = std::array<double, 3>{sample.a_m.x(), sample.a_m.y(), sample.a_m.z()};
    packet.rate_of_turn = std::array<double, 3>{sample.w_m.x(), sample.w_m.y(), sample.w_m.z()};
    packet.status_word = 0x00000003U;  // self test and filter valid bits set
    if (s_.config.imu_sdi) add_strapdown_increments(sample, packet);
    std::vector<std::uint8_t> frame = xsens::encode_mtdata2_frame(packet);
    // Serial line: bytes leave one after the other (10 bits per byte) and reads are FIFO.
    const auto wire_ns = static_cast<std::int64_t>(static_cast<double>(frame.size()) * 10.0 * 1e9 /
                                                   static_cast<double>(s_.config.imu_baud));
    const std::int64_t arrival =
        std::max(last_arrival_ + wire_ns, t_ns + draw_jitter_ns(rng_, 120e3, 0.004, 6e6));
    // Now and then a read returns a frame in two pieces.
    if (frame.size() > 8 && rng_.uniform() < 0.05) {
      const auto cut = static_cast<std::ptrdiff_t>(1 + rng_.below(frame.size() - 1));
      WireEvent first;
      first.kind = WireEvent::Kind::ImuBytes;
      first.arrival_ns = std::max(last_arrival_, arrival - wire_ns / 2);
      first.tau_s = sample.t;
      first.bytes.assign(frame.begin(), frame.begin() + cut);
      pending_.push_back(std::move(first));
      ends_sample_.push_back(false);
      frame.erase(frame.begin(), frame.begin() + cut);
    }
    WireEvent e;
    e.kind = WireEvent::Kind::ImuBytes;
    e.arrival_ns = arrival;
    e.tau_s = sample.t;
    e.bytes = std::move(frame);
    pending_.push_back(std::move(e));
    ends_sample_.push_back(true);
    last_arrival_ = arrival;
  }

  // DeltaQ / DeltaV over the sample period ending at this sample, as the MTi's strapdown
  // integration outputs them: the true increments (Simpson's rule on the spline) plus this
  // sample's measurement error (bias and noise) integrated over the period.
  void add_strapdown_increments(const ImuTruthSample& sample, xsens::MtData2Packet& packet) const {
    const double dt = synth_.period();
    const SplineSE3& spline = s_.motion.spline;
    const KinematicState x0 = spline.state(sample.t - dt);
    const KinematicState xm = spline.state(sample.t - 0.5 * dt);
    const KinematicState& x1 = sample.state;
    const Eigen::Matrix3d R_0toG_T = x0.R_ItoG.transpose();
    const Eigen::Vector3d f0 = ideal_specific_force(x0);
    const Eigen::Vector3d fm = R_0toG_T * xm.R_ItoG * ideal_specific_force(xm);
    const Eigen::Vector3d f1 = R_0toG_T * x1.R_ItoG * ideal_specific_force(x1);
    const Eigen::Vector3d dv = dt / 6.0 * (f0 + 4.0 * fm + f1) + dt * (sample.a_m - ideal_specific_force(x1));
    const Eigen::Quaterniond dq =
        (Eigen::Quaterniond(R_0toG_T * x1.R_ItoG) * so3::exp_quaternion(dt * (sample.w_m - x1.w_IinI))).normalized();
    packet.delta_v = std::array<double, 3>{dv.x(), dv.y(), dv.z()};
    packet.delta_q = std::array<double, 4>{dq.w(), dq.x(), dq.y(), dq.z()};
  }

  const Scenario& s_;
  TruthSink truth_;
  ImuSynthesizer synth_;
  Rng rng_;
  std::deque<bool> ends_sample_;
  std::size_t real_index_ = 0;
  std::uint64_t counter_ = 0;
  std::int64_t last_arrival_ = 0;
  bool done_ = false;
};

class Simulation::LidarStream final : public QueuedStream {
 public:
  explicit LidarStream(const Scenario& s)
      : s_(s), synth_(s.motion.spline, s.world, s.truth.lidar, s.config.lidar_options, derive_seed(s.config.seed, "lidar-noise")),
        rng_(derive_seed(s.config.seed, "lidar-arrival")) {
    // First position packet: the first whole UTC second of the LiDAR clock.
    const std::int64_t utc0 = lidar_host_ns(0) + s_.time.monotonic_to_realtime_ns;
    next_position_utc_ns_ = (utc0 / kNanosecondsPerSecond + 1) * kNanosecondsPerSecond;
  }

  void pop(WireEvent& event, Counts& counts) override {
    event = take();
    if (event.kind == WireEvent::Kind::LidarData) {
      ++counts.lidar_packets;
    } else {
      ++counts.position_packets;
    }
    counts.lidar_returns += event_returns_.front();
    event_returns_.pop_front();
  }

 private:
  // LiDAR clock reading (on the host base) for LiDAR time t_l since its start.
  std::int64_t lidar_host_ns(std::int64_t t_l_ns) const {
    return s_.time.host_start_ns + t_l_ns - s_.time.lidar_fold_ns;
  }

  void generate() override {
    if (done_) return;
    LidarPacket p = synth_.next();
    if (p.t_first_s > s_.motion.duration_s) {
      done_ = true;
      return;
    }
    const std::int64_t t_l_ns = seconds_to_nanoseconds(p.lidar_clock_first_s);
    const std::int64_t stamp_host = lidar_host_ns(t_l_ns);
    const std::int64_t utc_us = (stamp_host + clock_step_ns(p.t_first_s) + s_.time.monotonic_to_realtime_ns) / 1000;
    p.raw.timestamp_us = static_cast<std::uint32_t>(utc_us % static_cast<std::int64_t>(vlp16::kMicrosecondsPerHour));
    // Arrives after its last firing plus the minimum delay (the fold) and jitter.
    const std::int64_t arrival =
        std::max(last_arrival_ + 100'000, stamp_host + s_.time.lidar_fold_ns + draw_jitter_ns(rng_, 40e3, 0.002, 1e6));
    // Position packet(s) due before this data packet.
    while (next_position_utc_ns_ - s_.time.monotonic_to_realtime_ns + 300'000 <= arrival) {
      push_position(next_position_utc_ns_);
      next_position_utc_ns_ += kNanosecondsPerSecond;
    }
    WireEvent e;
    e.kind = WireEvent::Kind::LidarData;
    e.arrival_ns = arrival;
    e.tau_s = p.t_first_s;
    e.bytes.resize(vlp16::kDataPacketSize);
    vlp16::encode_data_packet(p.raw, std::span<std::uint8_t, vlp16::kDataPacketSize>(e.bytes.data(), vlp16::kDataPacketSize));
    pending_.push_back(std::move(e));
    event_returns_.push_back(p.returns);
    last_arrival_ = arrival;
  }

  // clock-step: the LiDAR's clock reads ahead while the fault lasts.
  std::int64_t clock_step_ns(double tau_s) const {
    return fault_active(s_.config.faults, FaultKind::ClockStep, tau_s) ? seconds_to_nanoseconds(kClockStep_s) : 0;
  }

  void push_position(std::int64_t utc_ns) {
    const std::int64_t reading_host = utc_ns - s_.time.monotonic_to_realtime_ns;
    const double tau = nanoseconds_to_seconds(reading_host + s_.time.lidar_fold_ns - s_.time.host_start_ns);
    const std::int64_t sensor_utc_ns = utc_ns + clock_step_ns(tau);
    vlp16::RawPositionPacket raw;
    raw.timestamp_us = static_cast<std::uint32_t>((sensor_utc_ns / 1000) % static_cast<std::int64_t>(vlp16::kMicrosecondsPerHour));
    raw.pps = vlp16::PpsStatus::Locked;
    raw.nmea = gprmc_sentence(sensor_utc_ns);
    WireEvent e;
    e.kind = WireEvent::Kind::LidarPosition;
    e.arrival_ns = std::max(last_arrival_ + 50'000, reading_host + 300'000);
    e.tau_s = tau;
    e.bytes.resize(vlp16::kPositionPacketSize);
    vlp16::encode_position_packet(raw, std::span<std::uint8_t, vlp16::kPositionPacketSize>(e.bytes.data(), vlp16::kPositionPacketSize));
    last_arrival_ = e.arrival_ns;
    pending_.push_back(std::move(e));
    event_returns_.push_back(0);
  }

  const Scenario& s_;
  LidarSynthesizer synth_;
  Rng rng_;
  std::deque<std::uint32_t> event_returns_;
  std::int64_t next_position_utc_ns_ = 0;
  std::int64_t last_arrival_ = 0;
  bool done_ = false;
};

class Simulation::CameraStream final : public Stream {
 public:
  explicit CameraStream(const Scenario& s)
      : s_(s), model_(s.truth.intrinsics), renderer_(model_, s.config.render),
        rng_(derive_seed(s.config.seed, "camera-arrival")), noise_seed_(derive_seed(s.config.seed, "camera-noise")) {}

  std::optional<std::int64_t> peek() override {
    if (done_) return std::nullopt;
    // Frames on the camera clock's grid, the first 50 ms into the recording.
    stamp_ns_ = s_.time.host_start_ns + seconds_to_nanoseconds(0.05 + static_cast<double>(index_) / s_.config.camera_rate_hz);
    tau_ = nanoseconds_to_seconds(stamp_ns_ - s_.time.host_start_ns) + s_.truth.camera.dt_StoI;
    if (tau_ > s_.motion.duration_s) {
      done_ = true;
      return std::nullopt;
    }
    if (!arrival_) arrival_ = stamp_ns_ + 12'000'000 + draw_jitter_ns(rng_, 1e6, 0.0, 0.0);  // readout + transfer
    return *arrival_;
  }

  void pop(WireEvent& event, Counts& counts) override {
    Eigen::Matrix3d R_ItoG;
    Eigen::Vector3d p_IinG;
    s_.motion.spline.pose(tau_, R_ItoG, p_IinG);
    const Extrinsics& T = s_.truth.camera;
    event.kind = WireEvent::Kind::CameraImage;
    event.arrival_ns = *arrival_;
    event.tau_s = tau_;
    event.stamp_ns = stamp_ns_;
    event.bytes.clear();
    event.image = renderer_.render(s_.world, R_ItoG * T.R_StoI, p_IinG + R_ItoG * T.p_SinI, noise_seed_ + index_);
    ++index_;
    arrival_.reset();
    ++counts.images;
  }

 private:
  const Scenario& s_;
  CameraModel model_;
  CameraRenderer renderer_;
  Rng rng_;
  std::uint64_t noise_seed_;
  std::uint64_t index_ = 0;
  std::int64_t stamp_ns_ = 0;
  double tau_ = 0.0;
  std::optional<std::int64_t> arrival_;
  bool done_ = false;
};

Simulation::Simulation(const Scenario& scenario, TruthSink truth)
    : faults_(scenario.config.faults), duration_(scenario.motion.duration_s) {
  // Tie order on equal arrival times: lidar, imu, camera (as the recording reader).
  if (scenario.config.lidar) streams_.push_back(std::make_unique<LidarStream>(scenario));
  streams_.push_back(std::make_unique<ImuStream>(scenario, std::move(truth)));
  if (scenario.config.camera) streams_.push_back(std::make_unique<CameraStream>(scenario));
}

Simulation::~Simulation() = default;

bool Simulation::next(WireEvent& event) {
  for (;;) {
    Stream* best = nullptr;
    std::int64_t best_arrival = 0;
    for (auto& s : streams_) {
      const auto a = s->peek();
      if (a && (best == nullptr || *a < best_arrival)) {
        best = s.get();
        best_arrival = *a;
      }
    }
    if (!injected_.empty() && (best == nullptr || injected_.begin()->first <= best_arrival)) {
      event = std::move(injected_.begin()->second);
      injected_.erase(injected_.begin());
      ++counts_.fault_added;
      return true;
    }
    if (best == nullptr) return false;
    best->pop(event, counts_);
    last_tau_ = std::max(last_tau_, event.tau_s);
    if (apply_faults(event)) return true;
    ++counts_.fault_dropped;
  }
}

bool Simulation::apply_faults(WireEvent& e) {
  if (faults_.empty()) return true;
  const double tau = e.tau_s;
  switch (e.kind) {
    case WireEvent::Kind::ImuBytes: return !fault_active(faults_, FaultKind::ImuGap, tau);
    case WireEvent::Kind::LidarPosition: return !fault_active(faults_, FaultKind::LidarGap, tau);
    case WireEvent::Kind::LidarData: {
      // The older copy is the stream as it was sent kLidarReplayDelay_s earlier: scheduled now,
      // sent when its time comes, if a lidar-replay fault is active then.
      const double replay_tau = tau + kLidarReplayDelay_s;
      if (fault_active(faults_, FaultKind::LidarReplay, replay_tau) && replay_tau <= duration_) {
        WireEvent copy = e;
        copy.arrival_ns += seconds_to_nanoseconds(kLidarReplayDelay_s) + 7'000;  // between live packets
        injected_.emplace(copy.arrival_ns, std::move(copy));
      }
      if (fault_active(faults_, FaultKind::LidarGap, tau)) return false;
      if (fault_active(faults_, FaultKind::LidarDuplicate, tau)) {
        WireEvent copy = e;
        copy.arrival_ns += kDuplicateDelay_ns;
        injected_.emplace(copy.arrival_ns, std::move(copy));
      }
      return true;
    }
    case WireEvent::Kind::CameraImage: alter_image(e); return true;
  }
  return true;
}

void Simulation::alter_image(WireEvent& e) {
  const bool frozen = fault_active(faults_, FaultKind::CameraFreeze, e.tau_s);
  if (frozen && !last_good_image_.empty()) {
    e.image = last_good_image_;  // the same pixels again; the stamp advances
    ++counts_.fault_altered;
  } else if (!frozen) {
    last_good_image_ = e.image;
  }
  if (fault_active(faults_, FaultKind::CameraDark, e.tau_s) && !e.image.empty()) {
    auto dark = std::make_shared<std::vector<std::uint8_t>>(*e.image.pixels);
    for (std::uint8_t& px : *dark) px = static_cast<std::uint8_t>(px / 32);
    e.image.pixels = std::move(dark);
    ++counts_.fault_altered;
  }
}

double Simulation::progress() const { return duration_ > 0.0 ? std::clamp(last_tau_ / duration_, 0.0, 1.0) : 1.0; }

}  // namespace licd::sim
