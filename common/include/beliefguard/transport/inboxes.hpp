// The receiving half every transport shares: per-topic inboxes filled from delivery threads (a
// vendor's listener, the in-memory bus), receipt validation with counters, liveliness counts, and
// how a receiver learns of a sample: the wait() a loop blocks in, or an arrival hook the delivery
// thread itself runs. No vendor headers.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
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
  /// own catch (allocation is the only thing that can fail here). Without an arrival hook it wakes
  /// wait(); with one, the delivery thread calls delivered() after its batch.
  template <typename Msg>
  void deliver(Msg&& m, const ParticipantKey* writer = nullptr) {
    using Plain = std::decay_t<Msg>;
    const Receipt verdict = receipt(m, mission_, writers_ ? &*writers_ : nullptr, writer);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!counters_[index_of(topic_of<Plain>)].count(verdict)) return;
      std::get<std::vector<Plain>>(inboxes_).push_back(std::forward<Msg>(m));
      if (hook_) return;
      pending_ = true;
    }
    // After unlocking: a waiter woken while the lock is held blocks again on the mutex, one more
    // sleep and wake-up on every sample's path.
    arrived_.notify_all();
  }

  /// The end of a delivery thread's batch of deliver()s: runs the arrival hook, if any, on this
  /// thread (outside every lock of this class).
  void delivered() {
    std::shared_ptr<const std::function<void()>> hook;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      hook = hook_;
    }
    if (!hook) return;
    // Hooks nest: a publish from one can deliver to a local reader on this same thread.
    struct InHook {
      const bool before = std::exchange(in_hook_, true);
      InHook() = default;
      ~InHook() { in_hook_ = before; }
      InHook(const InHook&) = delete;
      InHook& operator=(const InHook&) = delete;
    } const marked;
    (*hook)();
  }

  /// True on a thread that is running an arrival hook (of any Inboxes).
  static bool in_arrival_hook() { return in_hook_; }

  /// With a hook, the delivery thread runs it after each batch of samples instead of waking wait()
  /// (one thread wake-up less on every hop); liveliness and match changes still wake wait(). An
  /// empty function removes it; a call already running may still finish after that.
  void set_arrival_hook(std::function<void()> hook) {
    auto shared = hook ? std::make_shared<const std::function<void()>>(std::move(hook)) : nullptr;
    const std::lock_guard<std::mutex> lock(mutex_);
    hook_ = std::move(shared);
  }

  /// Wakes wait() as an arrival would.
  void wake() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      pending_ = true;
    }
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
  std::shared_ptr<const std::function<void()>> hook_;
  static thread_local bool in_hook_;
};

inline thread_local bool Inboxes::in_hook_ = false;

}  // namespace beliefguard::transport
