// The service's messages as plain C++ values: what crosses DDS, independent of any vendor's
// generated types. Each mirrors one IDL struct in idl/beliefguard/msg/ field for field.
#pragma once

#include <concepts>
#include <cstdint>
#include <string>
#include <vector>

#include "beliefguard/transport/ros_messages.hpp"

namespace beliefguard::transport {

// Every message but status carries `stamp` (builtin_interfaces/Time, last on the wire): when it was
// written, by the wall clock. A sender may set it (a robot: when it sensed); left 0, the DDS
// transports stamp it as they write it. Receipt rejects a nanosecond count of 1e9 or more.
//
// Every message but status carries `mission`, the mission identity: a 64-bit digest of the model
// and safety-spec files. A receiver given one (TransportOptions::mission) drops any other's data;
// the control plane (clock, heartbeat) is delivered whatever its mission, for the receiving node's
// MissionGate to judge.

/// Which model an observation or sensing sample belongs to, so which of its fields are set.
enum class ObservationKind : std::uint8_t {
  /// A .pomdp/.dpomdp model: `observation` only, the agent's local observation index in the model
  /// file's numbering (position_reading 0, the cell readings empty).
  kFlat = 0,
  /// The grid case study: position_reading and the cell readings only (`observation` 0).
  kGrid = 1,
};

/// world → agent: the raw sensing of one robot at step t (what its sensors read this step).
struct SensingMsg {
  std::uint32_t step = 0;
  std::uint32_t agent = 0;                        // robot index
  std::uint64_t mission = 0;                      // mission identity (above): another's is dropped
  ObservationKind kind = ObservationKind::kGrid;  // which fields are set (a uint8 on the wire)
  std::uint32_t observation = 0;                  // flat: local observation index; grid: 0
  std::uint32_t position_reading = 0;             // cell
  std::vector<std::uint32_t> sample_cells;        // map-frame footprint of the sample sensor
  std::vector<std::uint8_t> sample_positive;      // one 0/1 per sample cell
  std::vector<std::uint32_t> habitability_cells;
  std::vector<std::uint8_t> habitability_positive;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// agent → belief replicas: the local observation z_i^t (paper §II: shared with every agent).
struct ObservationMsg {
  std::uint32_t step = 0;
  std::uint32_t agent = 0;
  std::uint64_t mission = 0;                      // mission identity (above): another's is dropped
  ObservationKind kind = ObservationKind::kGrid;  // which fields are set (a uint8 on the wire)
  std::uint32_t observation = 0;                  // flat: local observation index; grid: 0
  std::uint32_t position_reading = 0;
  std::vector<std::uint32_t> sample_cells;
  std::vector<std::uint8_t> sample_positive;
  std::vector<std::uint32_t> habitability_cells;
  std::vector<std::uint8_t> habitability_positive;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// belief replica → planner, arbiter: b^t. Grid: the factors flattened in robot order (position of
/// robot 0..n−1, then habitability, then sample; each `cells` long). Flat model (.pomdp/.dpomdp):
/// the joint belief over the model's states in file order, with cells = robots = 0.
struct BeliefMsg {
  std::uint32_t step = 0;
  std::uint64_t mission = 0;       // mission identity (above): another's is dropped
  std::int32_t last_command = -1;  // the joint action a^{t−1} consumed (−1 at t = 0)
  std::uint32_t replica = 0;
  std::uint32_t cells = 0;
  std::uint32_t robots = 0;
  std::vector<double> values;  // grid: (robots + 2)·cells; flat model: one per state
  // belief_digest(values) (receipt.hpp): replicas must agree bit for bit
  std::uint64_t digest = 0;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// planner (or an outside ROS 2 planner) → arbiter: the nominal joint action for step t.
struct ProposalMsg {
  std::uint32_t step = 0;
  std::uint64_t mission = 0;  // mission identity (above): another's is dropped
  std::uint32_t joint_action = 0;
  std::string source;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// arbiter → agents (and the world): the approved joint action for step t with its decision report.
struct CommandMsg {
  std::uint32_t step = 0;
  std::uint64_t mission = 0;  // mission identity (above): another's is dropped
  std::uint32_t joint_action = 0;
  // Each agent's local action index, in agent order and the model file's numbering: a robot node
  // executes its own entry and never decodes the mixed-radix joint_action.
  std::vector<std::uint32_t> local_actions;
  std::int32_t proposed = -1;  // −1: no proposal arrived in time
  double h = 0.0;
  double margin = 0.0;
  bool filtered = false;
  bool feasible = true;
  // the scenario's fallback was commanded (late / missing / inconsistent input)
  bool fallback = false;
  std::string reason;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// agent → world: the action a robot executed for step t.
struct ActuationMsg {
  std::uint32_t step = 0;
  std::uint64_t mission = 0;  // mission identity (above): another's is dropped
  std::uint32_t agent = 0;
  std::uint32_t action = 0;  // its local action index (grid: grid::Move 0..4, stay/N/S/E/W)
  // the agent process's heartbeat incarnation: the world takes the actuation of the one its clock
  // opened the step to (ClockMsg::agent_incarnations)
  std::uint64_t incarnation = 0;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// What a clock sample says (a uint8 on the wire).
enum class ClockEvent : std::uint8_t {
  kStep = 0,     // step `step` is open
  kEnd = 1,      // the mission is over after `step` steps, with `outcome`
  kRefused = 2,  // `process`, started with mission `theirs`, is not part of this mission
};

/// How a mission ended, on the wire (a uint8): sim::Outcome and the world's own abort.
enum class ClockOutcome : std::uint8_t {
  kCompleted = 0,
  kSuccess = 1,
  kFailure = 2,
  kTimeout = 3,
  kAborted = 4,
};
const char* to_string(
    ClockOutcome o);  // "completed" | "success" | "failure" | "timeout" | "aborted"

/// world → every process: the mission's step clock, the only thing that opens a step or ends the
/// mission. Read by every service and robot node; of another mission only kRefused is read (by
/// the process it names).
struct ClockMsg {
  std::uint64_t mission = 0;
  ClockEvent event = ClockEvent::kStep;
  std::uint32_t step = 0;  // kStep: the step opened; kEnd: the number of steps
  ClockOutcome outcome = ClockOutcome::kCompleted;  // kEnd only
  std::string process;                              // kRefused only
  std::uint64_t theirs = 0;                         // kRefused only: that process's mission
  // kStep: per agent (agent order), the incarnation whose actuation of `step` the world takes, 0
  // while none was heard. An agent executes a step only once a kStep names its own incarnation:
  // no sample from before its start can, so no command of a closed step is ever executed.
  std::vector<std::uint64_t> agent_incarnations;
  ros::Time stamp = ros::Time();  // when written (above)
};

/// What a heartbeat says of its sender (a uint8 on the wire).
enum class HeartbeatState : std::uint8_t {
  kReady = 0,  // up, its readers exist, waiting for step 0
  kAlive = 1,  // running
};

/// Every process → the world (who is ready), the arbiter (which agents live), the agents (one
/// arbiter or two). Not filtered by mission at receipt: the world refuses another mission's process
/// by it.
struct HeartbeatMsg {
  std::uint64_t mission = 0;
  std::string process;  // world, agent-<name>, belief-<k>, planner, arbiter
  HeartbeatState state = HeartbeatState::kReady;
  std::uint64_t incarnation = 0;  // random per process start, never 0
  ros::Time stamp = ros::Time();  // when written (above)
};

/// Every process: liveliness and state, ROS `std_msgs/String` compatible (keyless, one `data`
/// field).
struct StatusMsg {
  std::string data;
};

/// A message of the project's own (not status): it carries a stamp.
template <typename Msg>
concept Stamped = requires(Msg m) {
  { m.stamp } -> std::same_as<ros::Time&>;
};

/// The stamp a transport writes for `own`: it, or the wall clock now when it is 0.
ros::Time stamp_to_write(const ros::Time& own);

}  // namespace beliefguard::transport
