// A belief replica: a deterministic state machine over (observations of step t, command of step
// t−1) → b^t. Replicas fed the same inputs publish the same bits, which the digest lets anyone
// check. Hot standby: every replica publishes every step and re-publishes its newest belief while
// it waits, so whichever replica the readers' exclusive ownership picks, the current b^t reaches
// them. A replica started mid-mission catches up from another replica's newest snapshot (state
// transfer).
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/sim/mission_model.hpp"
#include "beliefguard/transport/process_names.hpp"
#include "beliefguard/transport/transport.hpp"
#include "node.hpp"
#include "status.hpp"

namespace beliefguard::services {

struct BeliefOptions {
  std::uint32_t replica = 0;
  /// Observations are buffered at most this many steps ahead of the step being assembled: a
  /// standby that falls behind a fast owner (a loaded host) still has the observations the agents
  /// stopped re-sending once the owner's belief confirmed them; a far-future step is dropped.
  std::uint32_t window = 64;
  /// After the world's end, how long the replica may still take to publish the final belief; a
  /// replica stuck on an incomplete step then stops and reports failure.
  std::chrono::milliseconds end_grace{5000};
  /// While waiting for the next step's inputs the newest belief is published again this often:
  /// after an owner dies the readers' new owner must deliver the current step (readers drop repeats
  /// by step), and the belief topic's deadline is met between slow steps. 0 = never.
  std::chrono::milliseconds republish{200};
  /// Catching up: a snapshot that could be adopted is adopted as soon as an input of the step being
  /// assembled is known to be missed (a later sample of the same writer arrived: reliable DDS keeps
  /// each writer's order), or once the replica has been unable to form the step for this long.
  std::chrono::milliseconds catch_up_grace{1000};
  /// A replica that formed its own beliefs but has not formed step t while another replica
  /// announced b^t for this long is behind (an input came late or was lost): it stops publishing,
  /// withdraws its belief writer so the readers' exclusive ownership moves to a replica that is
  /// current (Cyclone DDS would keep a silent owner for as long as its lease holds), and catches up
  /// from a snapshot.
  std::chrono::milliseconds behind_grace{1000};
  /// A replica catching up (or caught up from a snapshot) keeps the newest this many steps of
  /// observations instead of `window`: snapshots and the command history may arrive well behind
  /// them (a restarted Cyclone replica got the owner's beliefs ~1 s, ~900 steps of an unpaced
  /// mission, late).
  std::uint32_t catch_up_window = 2048;
};

/// Every received observation is counted exactly once, in exactly one of these.
struct ObservationCounters {
  std::uint64_t accepted = 0;
  std::uint64_t malformed = 0;     // does not fit the model (agent, cells, sensors)
  std::uint64_t duplicate = 0;     // (step, agent) already held or already consumed
  std::uint64_t out_of_order = 0;  // beyond the buffering window
  // catching up: of a step an adopted snapshot covers, or older than the catch-up window
  std::uint64_t superseded = 0;
};

/// How this replica caught up, when it did not start with the mission.
struct CatchUp {
  // > 1 when the step after a snapshot was missed and it retried
  std::uint64_t snapshots_adopted = 0;
  std::uint64_t snapshots_rejected = 0;  // digest or shape did not check out
  // times it gave up its own beliefs (and the topic) to catch up again
  std::uint64_t fell_behind = 0;
  std::optional<std::uint32_t> from_replica;   // the last adopted snapshot's publisher
  std::optional<std::uint32_t> snapshot_step;  // … and its step s
  // the first b^t this replica formed after adopting (s + 1)
  std::optional<std::uint32_t> first_own_step;
};

class BeliefService final : public Node {
 public:
  BeliefService(const sim::MissionModel& model,
                BeliefOptions options,
                transport::Transport& transport);

  void poll(Clock::time_point now) override;
  bool done() const override {
    return (clock_.end_steps && next_step_ > *clock_.end_steps) || stalled_ ||
           !gate_.refused().empty();
  }
  int exit_code() const override {
    return !gate_.refused().empty() ? 2 : failed_ || stalled_ ? 1 : 0;
  }
  Health health() const override;

  /// The step whose belief is being assembled (every step below it has been published or adopted).
  std::uint32_t next_step() const { return next_step_; }
  const ObservationCounters& counters() const { return counters_; }
  const CatchUp& catch_up() const { return catch_up_; }
  /// False until this replica formed a belief itself (and again while it re-catches up after a lost
  /// input); it publishes nothing then.
  bool caught_up() const { return own_belief_; }
  /// b^{next_step−1}; nullptr before b^0.
  const sim::BeliefState* belief() const { return belief_.get(); }
  /// Beliefs this replica formed itself (adopted snapshots are not counted).
  std::uint64_t updates() const { return updates_; }
  std::uint64_t republished() const { return republished_; }

 private:
  struct Snapshot {
    transport::BeliefMsg msg;
    std::unique_ptr<sim::BeliefState> belief;
  };

  void on_observation(const transport::ObservationMsg& m);
  void on_command(const transport::CommandMsg& c);
  void on_belief(const transport::BeliefMsg& m, Clock::time_point now);
  bool try_consume(Clock::time_point now);
  bool try_adopt(Clock::time_point now);
  bool missed_input(std::uint32_t t) const;
  void on_peer_belief(std::uint32_t replica, std::uint32_t step);
  bool check_behind(Clock::time_point now);  // true: it just gave up its own beliefs
  void give_up_own_belief(const std::string& why);
  std::string name() const { return transport::replica_process(options_.replica); }
  /// Says `event` on the status topic in this replica's name.
  void announce(transport::StatusEvent event);

  const sim::MissionModel& model_;
  BeliefOptions options_;
  transport::Transport& transport_;
  std::unique_ptr<sim::BeliefState> belief_;  // b^{next_step−1}; nullptr before b^0
  std::uint32_t next_step_ = 0;
  std::map<std::uint32_t, std::vector<std::optional<sim::LocalObservation>>> observations_;
  std::map<std::uint32_t, std::uint32_t> commands_;  // step → commanded joint action
  ClockState clock_;                                 // the world's clock: started, and the end
  std::optional<Clock::time_point> end_seen_;
  // per agent: the newest step received
  std::vector<std::optional<std::uint32_t>> newest_observation_;
  std::optional<std::uint32_t> newest_command_;
  // the newest b^t another replica announced (status)
  std::optional<std::uint32_t> newest_peer_step_;
  std::optional<Clock::time_point>
      behind_since_;                // since when a peer has announced step behind_step_ …
  std::uint32_t behind_step_ = 0;   // … which this replica is still assembling
  bool stalled_ = false;            // the mission ended with this replica's belief incomplete
  bool ended_on_snapshot_ = false;  // … or while it caught up, on another's verified final belief
  // an observation impossible under the model: the replica stops (fail closed)
  bool failed_ = false;
  bool own_belief_ = false;           // formed its newest belief itself (not catching up)
  bool heard_snapshot_ = false;       // another replica's belief arrived: this one may be late
  std::optional<Snapshot> snapshot_;  // the newest verified snapshot of another replica
  std::optional<Clock::time_point> usable_since_;  // since when some snapshot ≥ next_step_ was held
  std::optional<transport::BeliefMsg> published_;  // the newest belief this replica published
  Clock::time_point published_at_{};
  std::uint64_t updates_ = 0;
  std::uint64_t republished_ = 0;
  ObservationCounters counters_;
  CatchUp catch_up_;
  Heartbeat heartbeat_;
  MissionGate gate_;
};

}  // namespace beliefguard::services
