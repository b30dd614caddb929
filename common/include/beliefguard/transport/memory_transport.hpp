// In-memory transport: every endpoint attached to one MemoryBus sees what the others publish, with
// the same validation as the DDS transports. For running every service in one process in tests.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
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
  void deliver(const Msg& m, Topic topic);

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

  void publish(const SensingMsg& m) override;
  void publish(const ObservationMsg& m) override;
  void publish(const BeliefMsg& m) override;
  void publish(const ProposalMsg& m) override;
  void publish(const CommandMsg& m) override;
  void publish(const ActuationMsg& m) override;
  void publish(const StatusMsg& m) override;
  void publish(const ClockMsg& m) override;
  void publish(const HeartbeatMsg& m) override;
  void subscribe(Topic t) override;
  std::vector<SensingMsg> take_sensing() override;
  std::vector<ObservationMsg> take_observations() override;
  std::vector<BeliefMsg> take_beliefs() override;
  std::vector<ProposalMsg> take_proposals() override;
  std::vector<CommandMsg> take_commands() override;
  std::vector<ActuationMsg> take_actuations() override;
  std::vector<StatusMsg> take_status() override;
  std::vector<ClockMsg> take_clock() override;
  std::vector<HeartbeatMsg> take_heartbeats() override;
  bool wait(std::chrono::milliseconds timeout) override;
  ReceiveCounters counters(Topic t) const override;
  std::string vendor() const override { return "memory"; }

  const std::string& name() const { return name_; }

 private:
  friend class MemoryBus;
  template <typename Msg>
  void receive(const Msg& m, Topic topic);
  template <typename Msg>
  std::vector<Msg> take(std::vector<Msg>& inbox);

  std::shared_ptr<MemoryBus> bus_;
  std::string name_;
  const std::optional<std::uint64_t> mission_;  // nullopt: any mission
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  bool pending_ = false;
  std::set<Topic> subscribed_;
  ReceiveCounters counters_[9];  // one per Topic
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

}  // namespace beliefguard::transport
