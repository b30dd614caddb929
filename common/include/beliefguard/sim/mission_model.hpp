// What every process of a mission needs from its model, whatever the model's kind: the agents and
// their local actions, local observations, the joint belief and its update (eq. 1), the barriers'
// h, the nominal planner, the decision (Algorithms 1–3) and the truth a world draws. The grid case
// study and flat .pomdp/.dpomdp models implement it; the services see only this interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "beliefguard/grid/grid_model.hpp"
#include "beliefguard/sim/outcome.hpp"
#include "beliefguard/synthesis/fallback_policy.hpp"
#include "beliefguard/synthesis/synthesis.hpp"

namespace beliefguard::sim {

enum class ModelKind { kFlat, kGrid };
const char* to_string(ModelKind kind);  // "flat" | "grid"

/// One agent's local observation z_i^t: a flat model's local observation index (the model file's
/// numbering), or a grid robot's position reading and map-frame detections.
using LocalObservation = std::variant<std::uint32_t, grid::RobotObservation>;
/// z^t: every agent's local observation, in agent order.
using JointObservation = std::vector<LocalObservation>;

/// A joint belief held by its model's code; the services store and pass it without looking inside.
class BeliefState {
 public:
  virtual ~BeliefState() = default;
  virtual std::unique_ptr<BeliefState> clone() const = 0;
  /// The wire form (BeliefMsg::values): a flat model's belief over its states in file order; the
  /// grid's factors flattened (position of robot 0..n−1, then habitability, then sample).
  virtual std::vector<double> values() const = 0;
};

/// For the paper lookahead: b^{t−1} and z^t.
struct PreviousBelief {
  const BeliefState& belief;
  const JointObservation& observation;
};

struct MissionDecision {
  DecisionReport report;
  std::vector<double> h;  // h_k(b^t) per constraint (grid: per carrier)
  double h_min = 0.0;     // min_k h_k(b^t); 0 without constraints
};

/// What a map display shows of a grid belief (row-major cells, x = c mod width, y = c div width).
struct MapView {
  int width = 0;
  int height = 0;
  std::vector<double> uninhabitable;     // per cell: P(uninhabitable); a wall 1
  std::vector<std::size_t> robot_cells;  // per robot: its most likely cell (the first of equals)
  // per robot, per local action: the cell the move aims at (its own cell for a stay or a wall)
  std::vector<std::vector<std::size_t>> aims;
};

/// The truth of one mission: what a world process (or simulate) keeps and the services never see.
class MissionTruth {
 public:
  virtual ~MissionTruth() = default;
  /// Every agent's observation of the open step: at t = 0 the grid's first sensing; a flat model
  /// observes only after an action (nullopt at t = 0).
  virtual const std::optional<JointObservation>& observation() const = 0;
  /// Closes the open step: the true transition under `joint_action`, then the next observation.
  virtual void execute(std::size_t joint_action) = 0;
  /// The grid's success or failure once reached; flat models have no terminal states (nullopt).
  virtual std::optional<Outcome> outcome() const = 0;
};

class MissionModel {
 public:
  virtual ~MissionModel() = default;

  virtual ModelKind kind() const = 0;
  /// The mission identity carried by every message: a digest of the model and spec files' bytes.
  std::uint64_t identity() const { return identity_; }

  virtual std::size_t num_agents() const = 0;
  /// The model's agent names (a .dpomdp without names: "0", "1", …; the grid: its robots' names).
  virtual const std::vector<std::string>& agent_names() const = 0;
  virtual std::size_t num_joint_actions() const = 0;
  virtual std::size_t num_local_actions(std::size_t agent) const = 0;
  /// Agent `agent`'s local action index in `joint_action` (mixed radix, first agent most
  /// significant).
  virtual std::size_t local_action(std::size_t joint_action, std::size_t agent) const = 0;
  virtual std::string local_action_name(std::size_t agent, std::size_t local_action) const = 0;
  /// The joint action of the agents' local actions (one per agent, each in range).
  std::size_t joint_action(const std::vector<std::size_t>& local_actions) const;
  std::optional<std::size_t> agent_index(const std::string& name) const;

  /// Whether z^0 exists (grid: the sensing at the start cells); without it b^0 is the prior.
  virtual bool observes_at_start() const = 0;
  /// "" when `z` can be agent `agent`'s observation in this model, else why not (for receipt
  /// checks).
  virtual std::string check_observation(std::size_t agent, const LocalObservation& z) const = 0;

  /// The prior: b^0 for a flat model; for the grid, the belief the first observation updates.
  virtual std::unique_ptr<BeliefState> prior() const = 0;
  /// eq. (1): b' from b, the executed joint action and z; nullptr when z is impossible (P(z|b,a) ≈
  /// 0).
  virtual std::unique_ptr<BeliefState> update(const BeliefState& b,
                                              std::size_t joint_action,
                                              const JointObservation& z) const = 0;
  /// The belief of a message's values; nullptr (with `why`) when their shape does not fit the
  /// model.
  virtual std::unique_ptr<BeliefState> from_values(const std::vector<double>& values,
                                                   std::string* why) const = 0;

  /// h_k(b) per constraint.
  virtual std::vector<double> h(const BeliefState& b) const = 0;
  /// The nominal planner's joint action at b (grid: the case study's planner; flat: the myopic
  /// reward-maximising joint action).
  virtual std::size_t propose(const BeliefState& b) const = 0;
  /// Decides at b^t on `proposed` with the mission's algorithm and the spec's α, lookahead and
  /// fallback. `previous` (paper lookahead): nullptr at the first decision or after a step decided
  /// without a belief (the lookahead then judges as `predicted`).
  virtual MissionDecision decide(const BeliefState& b,
                                 const PreviousBelief* previous,
                                 std::optional<std::size_t> proposed) const = 0;
  /// The mission's algorithm (chosen when the model was loaded), lookahead and fallback joint
  /// action.
  virtual Algorithm algorithm() const = 0;
  virtual Lookahead lookahead() const = 0;
  virtual std::optional<std::size_t> fallback() const = 0;
  /// The fallback's rules over the declared fallback: what the arbiter commands, what an agent
  /// executes alone.
  FallbackPolicy fallback_policy() const { return FallbackPolicy(fallback(), num_joint_actions()); }
  /// Steps after which a mission that reached no outcome ends: the grid's step limit (timeout),
  /// a flat model's --steps N (completed).
  virtual std::size_t step_limit() const = 0;
  virtual Outcome outcome_at_limit() const = 0;

  /// The truth of the mission of `seed` (the same seed lives the same mission everywhere).
  virtual std::unique_ptr<MissionTruth> truth(std::uint64_t seed) const = 0;

  /// The inadmissible joint action of highest reward at b, judged as decide() judges from b alone
  /// (what a planner that proposes unsafe actions proposes); nullopt when all are admissible.
  virtual std::optional<std::size_t> most_rewarding_unsafe(const BeliefState& b) const = 0;

  /// The map of b (grid missions); nullopt for a flat model, which has no map.
  virtual std::optional<MapView> map_view(const BeliefState& b) const = 0;

 protected:
  explicit MissionModel(std::uint64_t identity) : identity_(identity) {}

 private:
  std::uint64_t identity_;
};

/// FNV-1a 64 over the files' bytes, each preceded by its length: the mission identity.
std::uint64_t mission_identity(const std::vector<std::string>& file_contents);

}  // namespace beliefguard::sim
