// Agent liveness and clashes, judged as docs/design.md §3 asks: an agent is lost only when it is
// silent and the mission is stalled, and a clash (two live processes of one name) fails closed.
#include "agent_liveness.hpp"

#include <algorithm>
#include <utility>

#include "beliefguard/transport/process_names.hpp"

namespace beliefguard::services {
namespace {

constexpr std::chrono::milliseconds kResumeDiscoveryGrace{5000};
// Two incarnations of one agent both heard for this long are two live processes, not a restart (its
// heartbeat period is 250 ms: a sample in flight from the killed one overlaps by far less).
constexpr std::chrono::milliseconds kClashOverlap{750};

std::string comma_list(const std::vector<std::string>& items) {
  std::string list;
  for (const std::string& i : items) list += (list.empty() ? "" : ", ") + i;
  return list;
}

std::int64_t ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(to - from).count();
}

}  // namespace

AgentLiveness::AgentLiveness(std::vector<std::string> agents,
                             std::chrono::milliseconds lease,
                             std::string self,
                             bool resumed)
    : names_(std::move(agents)),
      lease_(lease),
      self_(std::move(self)),
      resumed_(resumed),
      agents_(names_.size()),
      incarnations_(lease, kClashOverlap) {}

void AgentLiveness::heard_arbiter(const std::string& incarnation, Clock::time_point now) {
  incarnations_.heard("arbiter", incarnation, now);
}

std::vector<LivenessNews> AgentLiveness::heard_agent(std::size_t robot,
                                                     const std::string& process,
                                                     const std::string& incarnation,
                                                     bool alive,
                                                     std::uint32_t step,
                                                     Clock::time_point now) {
  // Every heartbeat tells incarnations apart (two processes of one name are heard from the
  // start); only an alive one brings a lost agent back: a ready one could be a stale sample.
  incarnations_.heard(process, incarnation, now);
  Agent& a = agents_[robot];
  a.last_seen = now;
  if (!alive) return {};
  const bool new_incarnation = incarnation != a.incarnation;
  a.incarnation = incarnation;
  if (!a.lost) return {};
  return {back(robot, new_incarnation ? "its heartbeat, a new incarnation" : "its heartbeat again",
               step)};
}

std::vector<LivenessNews> AgentLiveness::belief_formed(std::uint32_t step,
                                                       std::uint32_t replica,
                                                       std::uint32_t awaited,
                                                       Clock::time_point now) {
  std::vector<LivenessNews> out;
  for (std::size_t r = 0; r < agents_.size(); ++r) {
    if (!agents_[r].lost || step < agents_[r].lost_at) continue;
    agents_[r].last_seen = now;
    out.push_back(back(r,
                       "its observation of step " + std::to_string(step) + " is in replica " +
                           std::to_string(replica) + "'s belief",
                       awaited));
  }
  return out;
}

LivenessNews AgentLiveness::back(std::size_t robot,
                                 const std::string& evidence,
                                 std::uint32_t step) {
  Agent& a = agents_[robot];
  a.lost = false;
  const std::string& name = names_[robot];
  return {{EventLevel::kInfo, "agent " + name + " is back: " + evidence},
          LogAgentBack{name, step, evidence, a.incarnation},
          std::nullopt};
}

std::vector<LivenessNews> AgentLiveness::writers(std::int32_t alive) {
  // Logged for diagnosis: the belief topic's reader requests a lease (the ROS-facing status reader
  // cannot, docs/design.md §4) and every participant has a writer on it.
  std::vector<LivenessNews> out;
  if (alive != last_alive_) {
    out.push_back({{EventLevel::kInfo, "liveliness: " + std::to_string(alive) +
                                           " live writers on the belief topic (most so far " +
                                           std::to_string(std::max(peak_alive_, alive)) + ")"},
                   std::nullopt,
                   std::nullopt});
    last_alive_ = alive;
  }
  peak_alive_ = std::max(peak_alive_, alive);
  return out;
}

std::vector<LivenessNews> AgentLiveness::check(std::uint32_t awaited, Clock::time_point now) {
  std::vector<LivenessNews> out;
  check_agent_clashes(awaited, now, out);
  check_arbiter_clash(awaited, now, out);
  check_lost(awaited, now, out);
  return out;
}

void AgentLiveness::check_agent_clashes(std::uint32_t step,
                                        Clock::time_point now,
                                        std::vector<LivenessNews>& out) {
  // Two live processes claiming one agent (a robot started twice, or another mission's agent on
  // this domain): the replicas keep whichever observation of a step came first, so the joint belief
  // may hold the other's. Latched like replicas that disagree: only a new mission can trust it
  // again.
  for (std::size_t r = 0; r < agents_.size(); ++r) {
    Agent& a = agents_[r];
    const std::string& name = names_[r];
    std::vector<std::string> clash = incarnations_.clashing(transport::agent_process(name), now);
    if (clash == a.clash) continue;
    if (!clash.empty() && a.clash.empty()) {
      const std::string what =
          "two processes claim agent " + name + " (incarnations " + comma_list(clash) + ")";
      out.push_back(
          {{EventLevel::kError, what + ": the joint belief may hold either's "
                                       "observations; every later step gets the fallback"},
           LogAgentClash{name, step, clash},
           LatchedFallback{FallbackCause::kAgentClash, "inconsistent: " + what}});
    } else if (clash.empty()) {
      out.push_back(
          {{EventLevel::kInfo,
            "agent " + name + ": one live process again (incarnation " + a.incarnation + ")"},
           std::nullopt,
           std::nullopt});
    }
    a.clash = std::move(clash);
  }
}

void AgentLiveness::check_arbiter_clash(std::uint32_t step,
                                        Clock::time_point now,
                                        std::vector<LivenessNews>& out) {
  // Another live arbiter (started twice, or another mission's on this domain): the agents cannot
  // tell its commands from this one's, and stop executing commands (they take the fallback); so
  // does this one.
  if (arbiter_clash_) return;
  const std::vector<std::string> arbiters = incarnations_.clashing("arbiter", now);
  if (arbiters.empty()) return;
  arbiter_clash_ = true;
  const std::string what =
      "two arbiters are alive (incarnations " + comma_list(arbiters) + "; this one " + self_ + ")";
  out.push_back({{EventLevel::kError, what + ": every later step gets the fallback"},
                 LogArbiterClash{step, arbiters, self_},
                 LatchedFallback{FallbackCause::kArbiterClash, "inconsistent: " + what}});
}

void AgentLiveness::check_lost(std::uint32_t step,
                               Clock::time_point now,
                               std::vector<LivenessNews>& out) {
  // A resumed arbiter also counts an agent it never heard from (one that died while the arbiter
  // was down must be noticed too), after a grace for discovery: a restarted participant can take
  // seconds to match every endpoint (Fast DDS, docs/design.md §4). A first start waits for the
  // agents' first status instead.
  if (!first_running_) first_running_ = now;
  if (resumed_ && now - *first_running_ > kResumeDiscoveryGrace)
    for (Agent& a : agents_)
      if (!a.last_seen) a.last_seen = *first_running_ + kResumeDiscoveryGrace - lease_;
  // Two independent signs before an agent is declared lost: it is silent longer than the lease,
  // and the mission is stalled as long (no step opened or decided, no replica formed the awaited
  // step's belief) — a loaded machine that delays a heartbeat while the steps go on does not stop
  // a healthy mission. (DDS liveliness is no quicker here: Fast DDS 2.9 counted a kill -9'd writer
  // alive until the participant's 5 s lease, so its counts are only logged.)
  if (now - activity_ <= lease_) return;
  for (std::size_t r = 0; r < agents_.size(); ++r) {
    Agent& a = agents_[r];
    if (a.lost || !a.last_seen || now - *a.last_seen <= lease_) continue;
    a.lost = true;
    a.lost_at = step;
    const std::int64_t silent = ms_between(*a.last_seen, now);
    const std::int64_t stalled = ms_between(activity_, now);
    const std::string& name = names_[r];
    out.push_back(
        {{EventLevel::kError, "agent " + name + " lost: silent for " + std::to_string(silent) +
                                  " ms, the mission stalled for " + std::to_string(stalled) +
                                  " ms; every step gets the fallback until it is back"},
         LogAgentLost{name, step, silent, stalled, last_alive_, peak_alive_},
         std::nullopt});
  }
}

std::vector<std::string> AgentLiveness::lost() const {
  std::vector<std::string> out;
  for (std::size_t r = 0; r < agents_.size(); ++r)
    if (agents_[r].lost) out.push_back(names_[r]);
  return out;
}

}  // namespace beliefguard::services
