#include "beliefguard/transport/memory_transport.hpp"

#include <algorithm>
#include <variant>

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
void MemoryBus::deliver(const Msg& m) {
  // Like DDS with RELIABLE + KEEP_ALL: every subscribed endpoint (the publisher too) gets every
  // sample.
  const std::lock_guard<std::mutex> lock(mutex_);
  for (MemoryTransport* t : endpoints_) t->receive(m);
}

MemoryTransport::MemoryTransport(std::shared_ptr<MemoryBus> bus,
                                 std::string name,
                                 std::optional<std::uint64_t> mission)
    : bus_(std::move(bus)), name_(std::move(name)), inboxes_(mission, -1) {
  bus_->attach(this);
}

MemoryTransport::~MemoryTransport() { bus_->detach(this); }

template <typename Msg>
void MemoryTransport::receive(const Msg& m) {
  {
    const std::lock_guard<std::mutex> lock(subscribed_mutex_);
    if (!subscribed_[index_of(topic_of<Msg>)]) return;
  }
  inboxes_.deliver(Msg(m));
}

void MemoryTransport::write(MessageRef m) {
  std::visit([this](const auto* msg) { bus_->deliver(*msg); }, m);
}

void MemoryTransport::subscribe(Topic t) {
  const std::lock_guard<std::mutex> lock(subscribed_mutex_);
  subscribed_[index_of(t)] = true;
}

}  // namespace beliefguard::transport
