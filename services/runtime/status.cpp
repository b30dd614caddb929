// The mission gate, the clock reader and the heartbeat.
#include "status.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iterator>
#include <random>
#include <sstream>

namespace beliefguard::services {

bool MissionGate::admit(const transport::ClockMsg& m) {
  if (m.mission == mission_) return true;
  if (refused_.empty() && m.event == transport::ClockEvent::kRefused && m.process == process_ &&
      m.theirs == mission_)
    refused_ = "the world of mission " + transport::hex_digest(m.mission) +
               " refused this process: it was started for mission " +
               transport::hex_digest(mission_) + " (other model or spec files)";
  return false;
}

std::vector<std::uint32_t> read_clock(transport::Transport& t,
                                      MissionGate& gate,
                                      ClockState& state) {
  std::vector<std::uint32_t> opened;
  for (const transport::ClockMsg& m : t.take<transport::ClockMsg>()) {
    if (!gate.admit(m)) continue;
    if (m.event == transport::ClockEvent::kStep) {
      state.started = true;
      if (!state.open_step || m.step >= *state.open_step) {
        state.open_step = m.step;
        state.agent_incarnations = m.agent_incarnations;  // opened again to a restarted agent
      }
      opened.push_back(m.step);
    } else if (m.event == transport::ClockEvent::kEnd) {
      state.started = true;
      if (!state.end_steps) {
        state.end_steps = m.step;
        state.outcome = m.outcome;
      }
    }
  }
  return opened;
}

Heartbeat::Heartbeat(std::string process,
                     std::uint64_t mission,
                     Liveness liveness,
                     std::vector<transport::Topic> needs,
                     std::chrono::milliseconds ready_period,
                     std::chrono::milliseconds alive_period)
    : process_(std::move(process)),
      mission_(mission),
      liveness_(liveness),
      needs_(std::move(needs)),
      ready_period_(ready_period),
      alive_period_(alive_period) {
  std::random_device device;  // only tells incarnations apart; never part of the mission's maths
  do {
    incarnation_ = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  } while (incarnation_ == 0);
}

void Heartbeat::tick(transport::Transport& t, std::chrono::steady_clock::time_point now) {
  const bool ready = state_ == transport::HeartbeatState::kReady;
  if (!ready && liveness_ == Liveness::kUntilStart) return;
  // Ready means the world and this process's first inputs can reach it: every needed reader has
  // matched a writer. Under DDS Security a match waits for the handshake and the key exchange,
  // which can take seconds after this process's own heartbeats already reach the world.
  if (ready) {
    bool matched = true;
    for (const transport::Topic topic : needs_) matched = matched && t.matched_writers(topic) != 0;
    if (!matched) {
      if (!waiting_since_) waiting_since_ = now;
      if (now - *waiting_since_ >= kRematchAfter) {
        for (const transport::Topic topic : needs_)
          if (t.matched_writers(topic) == 0) t.resubscribe(topic);
        waiting_since_ = now;
      }
      return;
    }
  }
  const auto period = ready ? ready_period_ : alive_period_;
  if (last_ && now - *last_ < period) return;
  last_ = now;
  t.publish(transport::HeartbeatMsg{mission_, process_, state_, incarnation_});
}

void IncarnationWatch::heard(const std::string& name,
                             const std::string& incarnation,
                             TimePoint now) {
  if (incarnation.empty()) return;
  auto& spans = heard_[name];
  for (auto it = spans.begin(); it != spans.end();)
    it = now - it->second.last > lease_ ? spans.erase(it) : std::next(it);
  const auto [it, inserted] = spans.try_emplace(incarnation, Span{now, now});
  if (!inserted) it->second.last = std::max(it->second.last, now);
}

std::vector<std::string> IncarnationWatch::clashing(const std::string& name, TimePoint now) const {
  const auto found = heard_.find(name);
  if (found == heard_.end()) return {};
  std::vector<std::pair<std::string, Span>> live;
  for (const auto& [incarnation, span] : found->second)
    if (now - span.last <= lease_) live.emplace_back(incarnation, span);
  // A restart: the old incarnation's last sample precedes the new one's first (give or take a
  // sample in flight), so the two spans overlap by less than `overlap`.
  for (std::size_t i = 0; i < live.size(); ++i)
    for (std::size_t j = i + 1; j < live.size(); ++j) {
      const TimePoint from = std::max(live[i].second.first, live[j].second.first);
      const TimePoint to = std::min(live[i].second.last, live[j].second.last);
      if (to - from >= overlap_) {
        std::vector<std::string> out;
        out.reserve(live.size());
        for (const auto& l : live) out.push_back(l.first);
        return out;  // std::map order: sorted
      }
    }
  return {};
}

}  // namespace beliefguard::services
