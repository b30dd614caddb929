#include "beliefguard/transport/memory_transport.hpp"

#include <algorithm>

namespace beliefguard::transport {

std::shared_ptr<MemoryBus> MemoryBus::create() {
  return std::shared_ptr<MemoryBus>(new MemoryBus());
}

std::unique_ptr<MemoryTransport> MemoryBus::endpoint(std::string name,
                                                     std::optional<std::uint64_t> mission) {
  return std::make_unique<MemoryTransport>(shared_from_this(), std::move(name), mission);
}

void MemoryBus::attach(MemoryTransport* t) {
  const std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.push_back(t);
}

void MemoryBus::detach(MemoryTransport* t) {
  const std::lock_guard<std::mutex> lock(mutex_);
  endpoints_.erase(std::remove(endpoints_.begin(), endpoints_.end(), t), endpoints_.end());
}

template <typename Msg>
void MemoryBus::deliver(const Msg& m, Topic topic) {
  // Like DDS with RELIABLE + KEEP_ALL: every subscribed endpoint (the publisher too) gets every
  // sample.
  const std::lock_guard<std::mutex> lock(mutex_);
  for (MemoryTransport* t : endpoints_) t->receive(m, topic);
}

MemoryTransport::MemoryTransport(std::shared_ptr<MemoryBus> bus,
                                 std::string name,
                                 std::optional<std::uint64_t> mission)
    : bus_(std::move(bus)), name_(std::move(name)), mission_(mission) {
  bus_->attach(this);
}

MemoryTransport::~MemoryTransport() { bus_->detach(this); }

template <typename Msg>
void MemoryTransport::receive(const Msg& m, Topic topic) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (subscribed_.count(topic) == 0) return;
  if (!counters_[static_cast<int>(topic)].count(receipt(m, mission_))) return;
  if constexpr (std::is_same_v<Msg, SensingMsg>) sensing_.push_back(m);
  if constexpr (std::is_same_v<Msg, ObservationMsg>) observations_.push_back(m);
  if constexpr (std::is_same_v<Msg, BeliefMsg>) beliefs_.push_back(m);
  if constexpr (std::is_same_v<Msg, ProposalMsg>) proposals_.push_back(m);
  if constexpr (std::is_same_v<Msg, CommandMsg>) commands_.push_back(m);
  if constexpr (std::is_same_v<Msg, ActuationMsg>) actuations_.push_back(m);
  if constexpr (std::is_same_v<Msg, StatusMsg>) status_.push_back(m);
  if constexpr (std::is_same_v<Msg, ClockMsg>) clock_.push_back(m);
  if constexpr (std::is_same_v<Msg, HeartbeatMsg>) heartbeats_.push_back(m);
  pending_ = true;
  arrived_.notify_all();
}

template <typename Msg>
std::vector<Msg> MemoryTransport::take(std::vector<Msg>& inbox) {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Msg> out;
  out.swap(inbox);
  return out;
}

void MemoryTransport::publish(const SensingMsg& m) { bus_->deliver(m, Topic::kSensing); }
void MemoryTransport::publish(const ObservationMsg& m) { bus_->deliver(m, Topic::kObservation); }
void MemoryTransport::publish(const BeliefMsg& m) { bus_->deliver(m, Topic::kBelief); }
void MemoryTransport::publish(const ProposalMsg& m) { bus_->deliver(m, Topic::kProposal); }
void MemoryTransport::publish(const CommandMsg& m) { bus_->deliver(m, Topic::kCommand); }
void MemoryTransport::publish(const ActuationMsg& m) { bus_->deliver(m, Topic::kActuation); }
void MemoryTransport::publish(const StatusMsg& m) { bus_->deliver(m, Topic::kStatus); }
void MemoryTransport::publish(const ClockMsg& m) { bus_->deliver(m, Topic::kClock); }
void MemoryTransport::publish(const HeartbeatMsg& m) { bus_->deliver(m, Topic::kHeartbeat); }

void MemoryTransport::subscribe(Topic t) {
  const std::lock_guard<std::mutex> lock(mutex_);
  subscribed_.insert(t);
}

std::vector<SensingMsg> MemoryTransport::take_sensing() { return take(sensing_); }
std::vector<ObservationMsg> MemoryTransport::take_observations() { return take(observations_); }
std::vector<BeliefMsg> MemoryTransport::take_beliefs() { return take(beliefs_); }
std::vector<ProposalMsg> MemoryTransport::take_proposals() { return take(proposals_); }
std::vector<CommandMsg> MemoryTransport::take_commands() { return take(commands_); }
std::vector<ActuationMsg> MemoryTransport::take_actuations() { return take(actuations_); }
std::vector<StatusMsg> MemoryTransport::take_status() { return take(status_); }
std::vector<ClockMsg> MemoryTransport::take_clock() { return take(clock_); }
std::vector<HeartbeatMsg> MemoryTransport::take_heartbeats() { return take(heartbeats_); }

bool MemoryTransport::wait(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  const bool got = arrived_.wait_for(lock, timeout, [this] { return pending_; });
  pending_ = false;
  return got;
}

ReceiveCounters MemoryTransport::counters(Topic t) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return counters_[static_cast<int>(t)];
}

}  // namespace beliefguard::transport
