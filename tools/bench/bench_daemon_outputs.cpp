// Costs on the daemon's pose path: encoding each output format, sending a datagram on
// loopback, publishing/reading the latest pose and moving measurements through the queues.
#include <benchmark/benchmark.h>

#include <algorithm>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include "licd/daemon/can_encoder.hpp"
#include "licd/daemon/latest_pose.hpp"
#include "licd/daemon/log.hpp"
#include "licd/daemon/mavlink_odometry.hpp"
#include "licd/daemon/pose_outputs.hpp"
#include "licd/daemon/pose_datagram.hpp"
#include "licd/daemon/sensor_queue.hpp"
#include "licd/daemon/udp_sender.hpp"

namespace {
using namespace licd::daemon;

PoseRecord pose() {
  PoseRecord r;
  r.sequence = 7;
  r.monotonic_ns = 123456789;
  r.p_IinG = {1, 2, 3};
  set_q_ItoG(r, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())));
  r.v_IinG = {3, 0.1, 0};
  pose_covariance(r) = Eigen::Matrix<double, 6, 6>::Identity() * 1e-3;
  r.cov_v_IinG = {1e-2, 0, 0, 0, 1e-2, 0, 0, 0, 1e-2};
  r.status = TrackingStatus::kTracking;
  return r;
}

void BM_PoseDatagramEncode(benchmark::State& state) {
  const PoseRecord r = pose();
  std::vector<std::uint8_t> out;
  for (auto _ : state) {
    out.clear();
    encode_pose_datagram(r, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_PoseDatagramEncode);

void BM_PoseDatagramDecode(benchmark::State& state) {
  const auto bytes = encode_pose_datagram(pose());
  for (auto _ : state) benchmark::DoNotOptimize(decode_pose_datagram(bytes));
}
BENCHMARK(BM_PoseDatagramDecode);

void BM_PoseJsonEncode(benchmark::State& state) {
  const PoseRecord r = pose();
  for (auto _ : state) benchmark::DoNotOptimize(encode_pose_json(r));
}
BENCHMARK(BM_PoseJsonEncode);

void BM_MavlinkOdometryFrame(benchmark::State& state) {
  const PoseRecord r = pose();
  MavlinkFramer framer(1, 197);
  for (auto _ : state) benchmark::DoNotOptimize(frame_odometry(framer, r));
}
BENCHMARK(BM_MavlinkOdometryFrame);

void BM_CanEncode(benchmark::State& state) {
  const PoseRecord r = pose();
  CanEncoder encoder({.fd = state.range(0) != 0});
  for (auto _ : state) benchmark::DoNotOptimize(encoder.encode(r));
}
BENCHMARK(BM_CanEncode)->Arg(0)->Arg(1);

// Encode + non-blocking send of one binary datagram to a loopback subscriber.
void BM_UdpEncodeAndSendLoopback(benchmark::State& state) {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket receiver(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  receiver.non_blocking(true);
  UdpDestination d;
  d.host = "127.0.0.1";
  d.port = receiver.local_endpoint().port();
  UdpSender sender({d});
  const PoseRecord r = pose();
  std::vector<std::uint8_t> out;
  std::array<std::uint8_t, 512> sink;
  for (auto _ : state) {
    out.clear();
    encode_pose_datagram(r, out);
    sender.send(out);
    state.PauseTiming();
    boost::system::error_code ec;
    while (receiver.receive(boost::asio::buffer(sink), 0, ec) > 0) {
    }
    state.ResumeTiming();
  }
  state.counters["dropped"] = static_cast<double>(sender.counters()[0].dropped);
}
BENCHMARK(BM_UdpEncodeAndSendLoopback);

void BM_LatestPoseStoreLoad(benchmark::State& state) {
  LatestPose latest;
  const PoseRecord r = pose();
  for (auto _ : state) {
    latest.store(r);
    benchmark::DoNotOptimize(latest.load());
  }
}
BENCHMARK(BM_LatestPoseStoreLoad);

void BM_SensorQueuePushPop(benchmark::State& state) {
  SensorQueue<std::array<double, 8>> q({1024, state.range(0) ? DropPolicy::kDropOldest : DropPolicy::kDropNewest});
  std::array<double, 8> item{}, out{};
  for (auto _ : state) {
    q.push(item);
    q.pop(out);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_SensorQueuePushPop)->Arg(0)->Arg(1);

// From PoseChannel::publish (what the estimator loop calls) to the datagram arriving at a
// loopback subscriber, through the output thread: wake-up, encode, send. p50/p99 in counters.
void BM_PublishToDatagramLatency(benchmark::State& state) {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket receiver(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  DaemonConfig config;
  add_command_line_outputs(config, {"127.0.0.1:" + std::to_string(receiver.local_endpoint().port())}, {}, {});
  PoseOutputs outputs(config);
  PoseChannel channel;
  OutputThreads threads(channel, outputs);
  PoseRecord r = pose();
  std::array<std::uint8_t, 512> sink;
  std::vector<double> latencies_us;
  for (auto _ : state) {
    ++r.sequence;
    const std::int64_t start = monotonic_now_ns();
    channel.publish(r);
    receiver.receive(boost::asio::buffer(sink));
    const double seconds = static_cast<double>(monotonic_now_ns() - start) * 1e-9;
    state.SetIterationTime(seconds);
    latencies_us.push_back(seconds * 1e6);
  }
  std::sort(latencies_us.begin(), latencies_us.end());
  state.counters["p50_us"] = latencies_us[latencies_us.size() / 2];
  state.counters["p99_us"] = latencies_us[latencies_us.size() * 99 / 100];
}
BENCHMARK(BM_PublishToDatagramLatency)->UseManualTime()->Iterations(5000);

}  // namespace

BENCHMARK_MAIN();
