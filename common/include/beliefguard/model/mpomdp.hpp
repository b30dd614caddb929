// The flat multi-agent POMDP (paper Definition 1): explicit states, sparse T and O per joint
// action, the reduced reward R(q,a). Immutable once built; everything else takes it by const
// reference.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "beliefguard/model/joint_space.hpp"

namespace beliefguard {

/// T_a(q, q') rows are "from" states: row-major so a row is one successor distribution.
using TransitionMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
/// O_a(q', z) stored by column: column z is the likelihood of z over successor states.
using ObservationMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor>;

struct AgentSpec {
  std::string name;
  std::vector<std::string> actions;
  std::vector<std::string> observations;
};

/// Whether the file's values are rewards (maximised) or costs (minimised). Values are never
/// negated.
enum class ValueSense { kReward, kCost };

struct Mpomdp {
  std::vector<AgentSpec> agents;
  std::vector<std::string> states;
  JointSpace joint_actions;
  JointSpace joint_observations;
  double discount = 1.0;
  ValueSense values = ValueSense::kReward;
  Eigen::VectorXd start;                        // p0, as written (never renormalised)
  std::vector<TransitionMatrix> transitions;    // [ja] : |Q|×|Q|,  T(q, a, q')
  std::vector<ObservationMatrix> observations;  // [ja] : |Q|×|Z|,  O(q', a, z)
  /// R(q,a) = Σ_q' T(q,a,q') Σ_z O(q',a,z) R(q,a,q',z)  (|Q|×|A|), in the file's own values.
  Eigen::MatrixXd reward;

  std::size_t num_states() const { return states.size(); }
  std::size_t num_joint_actions() const { return joint_actions.size(); }
  std::size_t num_joint_observations() const { return joint_observations.size(); }
  std::size_t num_agents() const { return agents.size(); }

  /// +1 for rewards, −1 for costs: multiply a file value by this to get "higher is better".
  double utility_sign() const { return values == ValueSense::kReward ? 1.0 : -1.0; }

  /// "listen,open-left" style name of a joint action / observation.
  std::string joint_action_name(std::size_t ja) const;
  std::string joint_observation_name(std::size_t jz) const;

  /// Reads a joint action written as a bare joint index ("4") or one part per agent joined by
  /// commas without spaces, each a name or a per-agent index ("listen,listen", "0,2").
  /// Returns nullopt and says why in `*why` when the text names no joint action.
  std::optional<std::size_t> find_joint_action(std::string_view text, std::string* why) const;
  /// The same for joint observations.
  std::optional<std::size_t> find_joint_observation(std::string_view text, std::string* why) const;
  /// A state by name or index.
  std::optional<std::size_t> find_state(std::string_view text) const;
};

}  // namespace beliefguard
