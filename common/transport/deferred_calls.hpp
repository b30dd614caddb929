// What a vendor transport cannot do on its own delivery thread (transport.hpp, run_deferred()):
// withdraw() and resubscribe() called while an arrival hook runs, and publishing on a topic whose
// listener this thread is inside. They are recorded and made later on the receiver's own thread.
// No vendor headers.
#pragma once

#include <array>
#include <cstdint>
#include <mutex>
#include <variant>
#include <vector>

#include "beliefguard/transport/inboxes.hpp"
#include "beliefguard/transport/topics.hpp"

namespace beliefguard::transport::detail {

class DeferredCalls {
 public:
  struct Due {
    std::vector<OwnedMessage> writes;  // in the order they were published
    std::array<bool, kTopicCount> withdraw{};
    std::array<bool, kTopicCount> resubscribe{};
  };

  /// Marks this thread as inside the listener of a reader of `t` for its lifetime (listeners nest
  /// when a publish delivers to a local reader on the publishing thread).
  class Listening {
   public:
    explicit Listening(Topic t) : before_(listening_) { listening_ |= bit(t); }
    ~Listening() { listening_ = before_; }
    Listening(const Listening&) = delete;
    Listening& operator=(const Listening&) = delete;

   private:
    std::uint32_t before_;
  };

  /// True when this thread runs an arrival hook: the call is recorded for later and `inboxes`'
  /// wait() is woken so the receiver's loop makes it soon.
  bool defer_withdraw(Topic t, Inboxes& inboxes) { return defer(due_.withdraw, t, inboxes); }
  bool defer_resubscribe(Topic t, Inboxes& inboxes) { return defer(due_.resubscribe, t, inboxes); }

  /// True when `m` must wait: this thread is inside the listener of a reader of its topic (a local
  /// reader's listener would wait for that listener, that is for this very thread), or earlier
  /// samples of its topic still wait (they leave in order). A publish also voids a withdraw that
  /// still waits: it re-creates the writer.
  bool defer_write(Topic t, MessageRef m, Inboxes& inboxes) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      due_.withdraw[index_of(t)] = false;
      if ((listening_ & bit(t)) == 0 && !writes_waiting_[index_of(t)]) return false;
      std::visit([&](const auto* msg) { due_.writes.emplace_back(*msg); }, m);
      writes_waiting_[index_of(t)] = true;
    }
    inboxes.wake();
    return true;
  }

  /// The recorded calls, forgotten here.
  Due take() {
    const std::lock_guard<std::mutex> lock(mutex_);
    Due out = std::move(due_);
    due_ = Due{};
    writes_waiting_ = {};
    return out;
  }

 private:
  static std::uint32_t bit(Topic t) { return std::uint32_t{1} << index_of(t); }

  bool defer(std::array<bool, kTopicCount>& calls, Topic t, Inboxes& inboxes) {
    if (!Inboxes::in_arrival_hook()) return false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      calls[index_of(t)] = true;
    }
    inboxes.wake();
    return true;
  }

  static_assert(kTopicCount <= 32, "one bit per topic");
  static thread_local std::uint32_t listening_;  // of every transport of the process
  std::mutex mutex_;
  Due due_;
  std::array<bool, kTopicCount> writes_waiting_{};
};

inline thread_local std::uint32_t DeferredCalls::listening_ = 0;

}  // namespace beliefguard::transport::detail
