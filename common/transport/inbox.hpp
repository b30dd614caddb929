// The receiving half both DDS transports share: per-topic inboxes filled from vendor callback
// threads, receipt validation with counters, liveliness counts, and the wait() the services block
// in. No vendor headers.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport::detail {

constexpr std::size_t kTopicCount = 9;
constexpr std::array<Topic, kTopicCount> kAllTopics = {
    Topic::kSensing,   Topic::kObservation, Topic::kBelief, Topic::kProposal, Topic::kCommand,
    Topic::kActuation, Topic::kStatus,      Topic::kClock,  Topic::kHeartbeat};

inline std::size_t index_of(Topic t) { return static_cast<std::size_t>(t); }

class Inboxes {
 public:
  /// `mission`: TransportOptions::mission, the samples of any other mission are dropped as foreign.
  explicit Inboxes(std::optional<std::uint64_t> mission) : mission_(mission) {}

  /// Called from a vendor's listener thread: validates, filters by mission, counts and queues.
  /// Never throws past the caller's own catch (allocation is the only thing that can fail here).
  template <typename Msg>
  void deliver(Topic topic, Msg&& m) {
    const Receipt verdict = receipt(m, mission_);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!counters_[index_of(topic)].count(verdict)) return;
      inbox<std::decay_t<Msg>>().push_back(std::forward<Msg>(m));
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
    out.swap(inbox<Msg>());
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

  void set_alive_writers(Topic t, std::int32_t alive) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      alive_[index_of(t)] = alive;
      pending_ = true;
    }
    // A peer's death is news too: wake a waiting service so it can react within its step deadline.
    arrived_.notify_all();
  }

  std::int32_t alive_writers(Topic t) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return alive_[index_of(t)];
  }

 private:
  template <typename Msg>
  std::vector<Msg>& inbox() {
    if constexpr (std::is_same_v<Msg, SensingMsg>) return sensing_;
    if constexpr (std::is_same_v<Msg, ObservationMsg>) return observations_;
    if constexpr (std::is_same_v<Msg, BeliefMsg>) return beliefs_;
    if constexpr (std::is_same_v<Msg, ProposalMsg>) return proposals_;
    if constexpr (std::is_same_v<Msg, CommandMsg>) return commands_;
    if constexpr (std::is_same_v<Msg, ActuationMsg>) return actuations_;
    if constexpr (std::is_same_v<Msg, StatusMsg>) return status_;
    if constexpr (std::is_same_v<Msg, ClockMsg>) return clock_;
    if constexpr (std::is_same_v<Msg, HeartbeatMsg>) return heartbeats_;
  }

  const std::optional<std::uint64_t> mission_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  bool pending_ = false;
  std::array<ReceiveCounters, kTopicCount> counters_{};
  std::array<std::int32_t, kTopicCount> alive_{};
  std::vector<SensingMsg> sensing_;
  std::vector<ObservationMsg> observations_;
  std::vector<BeliefMsg> beliefs_;
  std::vector<ProposalMsg> proposals_;
  std::vector<CommandMsg> commands_;
  std::vector<ActuationMsg> actuations_;
  std::vector<StatusMsg> status_;
  std::vector<ClockMsg> clock_;
  std::vector<HeartbeatMsg> heartbeats_;
};

/// The short name of a topic ("belief"), which the QoS profiles are keyed by.
inline const char* short_name(Topic t) {
  const char* full = topic_name(t);
  const char* slash = full;
  for (const char* p = full; *p != '\0'; ++p)
    if (*p == '/') slash = p + 1;
  return slash;
}

}  // namespace beliefguard::transport::detail
