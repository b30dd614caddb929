// Which agents are alive, lost or claimed by two processes, and whether a second arbiter is
// alive: from the heartbeats, the replicas' progress and the mission's own progress.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "decision_log_format.hpp"
#include "node.hpp"
#include "node_events.hpp"
#include "status.hpp"

namespace beliefguard::services {

/// Something the arbiter says (`event`), logs (`line`, agent_lost … arbiter_clash) and, for a
/// clash, fails closed on (`latch`).
struct LivenessNews {
  NodeEvent event;
  std::optional<DecisionLogRecord> line;
  std::optional<LatchedFallback> latch;
};

class AgentLiveness {
 public:
  /// `agents`: the model's agent names; `lease`: an agent silent this long (while the mission is
  /// stalled as long) is lost; `self`: this arbiter's incarnation (hex); `resumed`: this arbiter
  /// continues an earlier one's mission (agents it never heard from count as silent, after a
  /// grace for discovery).
  AgentLiveness(std::vector<std::string> agents,
                std::chrono::milliseconds lease,
                std::string self,
                bool resumed);

  /// An arbiter's heartbeat (this one's included).
  void heard_arbiter(const std::string& incarnation, Clock::time_point now);
  /// Agent `robot`'s heartbeat as `process`; `alive` false for a ready one (maybe a stale sample:
  /// it does not bring a lost agent back). `step`: the step awaited.
  std::vector<LivenessNews> heard_agent(std::size_t robot,
                                        const std::string& process,
                                        const std::string& incarnation,
                                        bool alive,
                                        std::uint32_t step,
                                        Clock::time_point now);
  /// Replica `replica` formed b^`step`: every agent's observation of that step exists, so an
  /// agent lost at or before it is back. `awaited`: the step awaited.
  std::vector<LivenessNews> belief_formed(std::uint32_t step,
                                          std::uint32_t replica,
                                          std::uint32_t awaited,
                                          Clock::time_point now);
  /// The mission moved on (a step opened or decided, a replica formed a new belief): not stalled.
  void mission_moved(Clock::time_point now) { activity_ = now; }
  /// The belief topic's live writers (logged when the count changes).
  std::vector<LivenessNews> writers(std::int32_t alive);
  /// While the mission runs: new clashes, then agents newly lost. `awaited`: the step awaited.
  std::vector<LivenessNews> check(std::uint32_t awaited, Clock::time_point now);

  /// Robots whose agent is lost now.
  std::vector<std::string> lost() const;

 private:
  struct Agent {
    std::optional<Clock::time_point> last_seen;  // none until heard from
    std::string incarnation;
    bool lost = false;
    std::uint32_t lost_at = 0;       // the step awaited when it was declared lost
    std::vector<std::string> clash;  // the incarnations heard while two or more live ones claim it
  };

  LivenessNews back(std::size_t robot, const std::string& evidence, std::uint32_t step);
  void check_agent_clashes(std::uint32_t step,
                           Clock::time_point now,
                           std::vector<LivenessNews>& out);
  void check_arbiter_clash(std::uint32_t step,
                           Clock::time_point now,
                           std::vector<LivenessNews>& out);
  void check_lost(std::uint32_t step, Clock::time_point now, std::vector<LivenessNews>& out);

  std::vector<std::string> names_;
  std::chrono::milliseconds lease_;
  std::string self_;
  bool resumed_;
  std::vector<Agent> agents_;  // per robot
  IncarnationWatch incarnations_;
  Clock::time_point activity_ = Clock::now();       // the mission's last progress
  std::optional<Clock::time_point> first_running_;  // when this arbiter first saw the mission run
  std::int32_t last_alive_ = -2;
  std::int32_t peak_alive_ = -1;  // most live belief-topic writers seen at once
  bool arbiter_clash_ = false;    // latched
};

}  // namespace beliefguard::services
