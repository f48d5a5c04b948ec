#include <gtest/gtest.h>

#include <string>
#include <thread>

#include "licd/daemon/latest_pose.hpp"
#include "licd/daemon/sensor_queue.hpp"

namespace licd::daemon {
namespace {

std::vector<int> drain(SensorQueue<int>& q) {
  std::vector<int> out;
  int v = 0;
  while (q.pop(v)) out.push_back(v);
  return out;
}

TEST(SensorQueue, DropNewestKeepsWhatIsQueued) {
  SensorQueue<int> q({4, DropPolicy::kDropNewest});
  int accepted = 0;
  for (int i = 0; i < 6; ++i) accepted += q.push(i);
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(drain(q), (std::vector<int>{0, 1, 2, 3}));
  const auto c = q.counters();
  EXPECT_EQ(c.pushed, 4u);
  EXPECT_EQ(c.dropped, 2u);
  EXPECT_EQ(c.popped, 4u);
  EXPECT_EQ(c.high_water, 4u);
}

TEST(SensorQueue, DropOldestKeepsTheFreshest) {
  SensorQueue<int> q({4, DropPolicy::kDropOldest});
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_EQ(drain(q), (std::vector<int>{2, 3, 4, 5}));
  const auto c = q.counters();
  EXPECT_EQ(c.pushed, 6u);
  EXPECT_EQ(c.dropped, 2u);
  EXPECT_EQ(c.popped, 4u);
  EXPECT_EQ(c.high_water, 4u);
  // Works again after draining, across the ring's wrap-around.
  for (int i = 10; i < 13; ++i) q.push(i);
  EXPECT_EQ(drain(q), (std::vector<int>{10, 11, 12}));
}

TEST(SensorQueue, CountersAppearInTheStatusJson) {
  SensorQueue<int> q({4, DropPolicy::kDropOldest});
  StatusBoard board;
  register_queue_status(board, "queues.lidar", q);
  for (int i = 0; i < 7; ++i) q.push(i);
  EXPECT_EQ(board.to_json(),
            "{\"queues.lidar\":{\"drop\":\"oldest\",\"capacity\":4,\"pushed\":7,\"dropped\":3,"
            "\"popped\":0,\"high_water\":4}}");
}

TEST(SensorQueue, HighWaterMarkTracksTheDeepestFill) {
  SensorQueue<int> q({8, DropPolicy::kDropNewest});
  for (int i = 0; i < 5; ++i) q.push(i);
  drain(q);
  q.push(1);
  EXPECT_EQ(q.counters().high_water, 5u);
}

// A producer and a consumer at full speed: order is preserved and every item is either
// delivered or counted as dropped, for both policies. Heap-allocated strings make a torn or
// doubly-owned element visible (and trip the sanitizers).
void stress(DropPolicy policy) {
  constexpr int kItems = 200000;
  SensorQueue<std::string> q({64, policy});
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (int i = 0; i < kItems; ++i) q.push("measurement-number-" + std::to_string(i));
    done.store(true, std::memory_order_release);
  });
  std::vector<int> seen;
  std::string item;
  for (;;) {
    if (q.pop(item)) {
      ASSERT_EQ(item.rfind("measurement-number-", 0), 0u);
      seen.push_back(std::stoi(item.substr(19)));
    } else if (done.load(std::memory_order_acquire)) {
      while (q.pop(item)) seen.push_back(std::stoi(item.substr(19)));
      break;
    }
  }
  producer.join();
  for (std::size_t i = 1; i < seen.size(); ++i) ASSERT_LT(seen[i - 1], seen[i]) << "at " << i;
  const auto c = q.counters();
  EXPECT_EQ(c.popped, seen.size());
  EXPECT_EQ(seen.size() + c.dropped, static_cast<std::uint64_t>(kItems));
  EXPECT_LE(c.high_water, 64u);
}

TEST(SensorQueue, ConcurrentDropNewestLosesNothingUncounted) { stress(DropPolicy::kDropNewest); }
TEST(SensorQueue, ConcurrentDropOldestLosesNothingUncounted) { stress(DropPolicy::kDropOldest); }

TEST(LatestPose, EmptyUntilTheFirstStore) {
  LatestPose latest;
  EXPECT_FALSE(latest.load());
  EXPECT_FALSE(latest.try_load());
  PoseRecord r;
  r.sequence = 5;
  latest.store(r);
  ASSERT_TRUE(latest.load());
  EXPECT_EQ(latest.load()->sequence, 5u);
  ASSERT_TRUE(latest.try_load(1));  // no writer running: the first attempt succeeds
  EXPECT_EQ(latest.try_load(1)->sequence, 5u);
  EXPECT_EQ(latest.version(), 1u);
}

// Readers never see a mix of two poses while the writer publishes at full speed: with load(),
// and with try_load(), which may give up (nullopt) but never returns a torn record.
TEST(LatestPose, ReadersSeeOnlyWholeRecords) {
  LatestPose latest;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint32_t k = 1; !stop.load(std::memory_order_relaxed); ++k) {
      PoseRecord r;
      r.sequence = k;
      r.monotonic_ns = k;
      r.p_IinG = {1.0 * k, 2.0 * k, 3.0 * k};
      r.cov_pose.fill(static_cast<double>(k));
      r.reset_counter = static_cast<std::uint8_t>(k);
      latest.store(r);
    }
  });
  std::atomic<std::uint64_t> tried_ok{0};
  auto reader = [&](int reads, std::uint64_t& torn) {
    std::uint32_t last = 0;
    for (int i = 0; i < reads; ++i) {
      const bool use_try = i % 2 == 1;
      const auto r = use_try ? latest.try_load(1) : latest.load();
      if (!r) continue;
      if (use_try) tried_ok.fetch_add(1, std::memory_order_relaxed);
      const double k = r->sequence;
      bool whole = r->monotonic_ns == r->sequence && r->p_IinG[2] == 3 * k &&
                   r->cov_pose[0] == k && r->cov_pose[35] == k &&
                   r->reset_counter == static_cast<std::uint8_t>(r->sequence) && r->sequence >= last;
      torn += !whole;
      last = r->sequence;
    }
  };
  // On a loaded machine the writer may start late: read only once it writes (else every read
  // would see nothing and check nothing).
  while (latest.version() == 0) std::this_thread::yield();
  std::uint64_t torn_a = 0, torn_b = 0;
  std::thread a(reader, 100000, std::ref(torn_a));
  reader(100000, torn_b);
  a.join();
  stop = true;
  writer.join();
  EXPECT_EQ(torn_a + torn_b, 0u);
  EXPECT_GT(latest.version(), 0u);
  EXPECT_GT(tried_ok.load(), 0u);  // try_load did read records, not only give up
}

}  // namespace
}  // namespace licd::daemon
