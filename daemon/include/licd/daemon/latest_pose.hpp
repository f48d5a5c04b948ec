#pragma once
// The newest pose, published by the estimator thread and read by any number of output threads
// without locks: a sequence lock over atomic 64-bit words (no data race in the C++ sense,
// since every shared access is atomic). The writer never waits; a reader retries only while a
// write is in progress (a few hundred nanoseconds).
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>

#include "licd/daemon/pose_record.hpp"

namespace licd::daemon {

template <typename T>
class SeqLockSnapshot {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  // Single writer.
  void store(const T& value) {
    std::array<std::uint64_t, kWords> words{};
    std::memcpy(words.data(), &value, sizeof(T));
    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(words[i], std::memory_order_relaxed);
    sequence_.store(s + 2, std::memory_order_release);
  }

  // Any number of readers. nullopt until the first store.
  std::optional<T> load() const {
    for (;;) {
      const std::uint64_t before = sequence_.load(std::memory_order_acquire);
      if (before == 0) return std::nullopt;
      if (auto v = read_at(before)) return v;
    }
  }

  // As load(), but nullopt after `attempts` tries that met a write in progress: a SCHED_FIFO
  // reader must not spin on a lower-priority writer it preempted on the same CPU (the writer
  // would never get to finish). The caller keeps using its previous copy.
  std::optional<T> try_load(int attempts = 4) const {
    for (int i = 0; i < attempts; ++i) {
      const std::uint64_t before = sequence_.load(std::memory_order_acquire);
      if (before == 0) return std::nullopt;
      if (auto v = read_at(before)) return v;
    }
    return std::nullopt;
  }

  // Number of stores so far (a reader can tell whether anything new arrived).
  std::uint64_t version() const { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  // The value if no write started or ran since sequence `before` was read.
  std::optional<T> read_at(std::uint64_t before) const {
    if (before & 1) return std::nullopt;
    std::array<std::uint64_t, kWords> words;
    for (std::size_t i = 0; i < kWords; ++i) words[i] = words_[i].load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (sequence_.load(std::memory_order_relaxed) != before) return std::nullopt;
    T value;
    std::memcpy(static_cast<void*>(&value), words.data(), sizeof(T));  // trivially copyable
    return value;
  }

  std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

using LatestPose = SeqLockSnapshot<PoseRecord>;

}  // namespace licd::daemon
