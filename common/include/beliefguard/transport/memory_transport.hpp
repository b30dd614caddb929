// In-memory transport: every endpoint attached to one MemoryBus sees what the others publish, with
// the same validation as the DDS transports. For running every service in one process in tests.
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport {

class MemoryTransport;

/// The shared medium; endpoints hold it by shared_ptr, so it outlives them.
class MemoryBus : public std::enable_shared_from_this<MemoryBus> {
 public:
  static std::shared_ptr<MemoryBus> create();
  /// A new endpoint on this bus; with a `mission` it drops other missions' samples, as
  /// TransportOptions::mission does.
  std::unique_ptr<MemoryTransport> endpoint(std::string name,
                                            std::optional<std::uint64_t> mission = std::nullopt);

 private:
  friend class MemoryTransport;
  MemoryBus() = default;
  void attach(MemoryTransport* t);
  void detach(MemoryTransport* t);
  template <typename Msg>
  void deliver(const Msg& m);

  std::mutex mutex_;
  std::vector<MemoryTransport*> endpoints_;
};

class MemoryTransport final : public Transport {
 public:
  MemoryTransport(std::shared_ptr<MemoryBus> bus,
                  std::string name,
                  std::optional<std::uint64_t> mission = std::nullopt);
  ~MemoryTransport() override;
  MemoryTransport(const MemoryTransport&) = delete;
  MemoryTransport& operator=(const MemoryTransport&) = delete;

  void subscribe(Topic t) override;
  std::string vendor() const override { return "memory"; }

  const std::string& name() const { return name_; }

 protected:
  void write(MessageRef m) override;
  Inboxes& inboxes() const override { return inboxes_; }

 private:
  friend class MemoryBus;
  template <typename Msg>
  void receive(const Msg& m);

  std::shared_ptr<MemoryBus> bus_;
  std::string name_;
  mutable std::mutex subscribed_mutex_;
  std::array<bool, kTopicCount> subscribed_{};
  mutable Inboxes inboxes_;  // liveliness untracked: alive_writers() is −1
};

}  // namespace beliefguard::transport
