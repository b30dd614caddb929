// The receiving half every transport shares: per-topic inboxes filled from delivery threads (a
// vendor's listener, the in-memory bus), receipt validation with counters, liveliness counts, and
// the wait() the services block in. No vendor headers.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "beliefguard/transport/receipt.hpp"
#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport {

class Inboxes {
 public:
  /// `mission`: TransportOptions::mission, the samples of any other mission are dropped as foreign.
  /// `untracked_liveliness`: what alive_writers() says before (or without) any liveliness report.
  /// `writers`: in a secure mission, every identity by its participant key; a sample is then
  /// delivered only when its authenticated writer may say it (receipt()).
  explicit Inboxes(std::optional<std::uint64_t> mission,
                   std::int32_t untracked_liveliness = 0,
                   std::optional<std::map<ParticipantKey, Identity>> writers = std::nullopt)
      : mission_(mission), writers_(std::move(writers)) {
    alive_.fill(untracked_liveliness);
    matched_.fill(untracked_liveliness);
  }

  /// Called from a delivery thread: validates, filters by mission, judges the writer (`writer`: its
  /// participant key when the vendor knows it), counts and queues. Never throws past the caller's
  /// own catch (allocation is the only thing that can fail here).
  template <typename Msg>
  void deliver(Msg&& m, const ParticipantKey* writer = nullptr) {
    using Plain = std::decay_t<Msg>;
    const Receipt verdict = receipt(m, mission_, writers_ ? &*writers_ : nullptr, writer);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!counters_[index_of(topic_of<Plain>)].count(verdict)) return;
      std::get<std::vector<Plain>>(inboxes_).push_back(std::forward<Msg>(m));
      pending_ = true;
    }
    // After unlocking: a waiter woken while the lock is held blocks again on the mutex, one more
    // sleep and wake-up on every sample's path.
    arrived_.notify_all();
  }

  template <typename Msg>
  std::vector<Msg> take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Msg> out;
    out.swap(std::get<std::vector<Msg>>(inboxes_));
    return out;
  }

  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool got = arrived_.wait_for(lock, timeout, [this] { return pending_; });
    pending_ = false;
    return got;
  }

  ReceiveCounters counters(Topic t) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return counters_[index_of(t)];
  }

  // A peer's death (or a new match) is news too: wake a waiting service so it can react within
  // its step deadline.
  void set_alive_writers(Topic t, std::int32_t alive) { set_count(alive_, t, alive); }

  std::int32_t alive_writers(Topic t) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return alive_[index_of(t)];
  }

  void set_matched_writers(Topic t, std::int32_t matched) { set_count(matched_, t, matched); }

  std::int32_t matched_writers(Topic t) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return matched_[index_of(t)];
  }

 private:
  void set_count(std::array<std::int32_t, kTopicCount>& counts, Topic t, std::int32_t n) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      counts[index_of(t)] = n;
      pending_ = true;
    }
    arrived_.notify_all();
  }

  const std::optional<std::uint64_t> mission_;
  const std::optional<std::map<ParticipantKey, Identity>> writers_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  bool pending_ = false;
  std::array<ReceiveCounters, kTopicCount> counters_{};
  std::array<std::int32_t, kTopicCount> alive_{};
  std::array<std::int32_t, kTopicCount> matched_{};
  InboxTuple inboxes_;
};

}  // namespace beliefguard::transport
