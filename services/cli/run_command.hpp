// `beliefguard run`: the distributed mission — every service as its own OS process over DDS on
// loopback, the outcome, logs, decision log and mission picture in --out; never hangs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "transport_factory.hpp"

namespace beliefguard::cli {

struct RunOptions {
  std::string scenario;   // a grid scenario; default deploy/scenarios/subt-12x12.yaml
  std::string model;      // or a .pomdp/.dpomdp model with its
  std::string spec;       // safety spec and
  std::size_t steps = 0;  // the mission's length
  // no agent process is started: other nodes (robots, ROS 2) play them
  bool external_agents = false;
  bool external_planner = false;  // --planner external: a node of yours publishes the proposals
  bool world_external = false;  // --world external: the robots keep the truth; the world the clock
  std::uint64_t seed = 1;
  // A deployment (transport/vendors.hpp): one vendor for every process, or mixed.
  std::string dds = services::default_vendor();
  std::uint32_t replicas = 2;  // hot standby by default (issue 5)
  std::uint32_t domain = 0;
  std::string out_dir = "beliefguard-run";
  bool json = false;
  std::string algorithm;  // filter | greedy | per-agent; "": the spec's (a scenario: filter)
  std::string search = "factored";     // every process's --search
  std::string answer_in = "callback";  // every process's --answer-in
  std::uint32_t step_timeout_ms = 5000;
  // The world's deadline for every process to come up; nullopt: 30 s, 120 s with --secure (every
  // pair of participants makes a DDS Security handshake first).
  std::optional<std::uint32_t> start_timeout_ms;
  std::uint32_t timeout_s = 600;    // the whole mission, start-up included
  std::string qos_dir;              // default: deploy/qos of the source tree
  std::vector<std::string> faults;  // --fault SPEC, in order (fault_plan.hpp)
  // Soak (`beliefguard soak`): random kill/restart faults drawn from fault_seed, a time bound that
  // ends the run without counting as a failure, and a report of memory and unchecked commands.
  bool soak = false;
  std::uint32_t random_faults = 0;
  std::uint64_t fault_seed = 1;
  std::uint32_t stop_after_s = 0;  // 0: no time bound (the mission's own end)
  // Multi-host (deploy/netns): each child in its host's network namespace, no --loopback; peers:
  // unicast discovery.
  std::string placement;      // file of "PROCESS NAMESPACE" lines ("" = every process on loopback)
  std::string peers;          // A,B,… passed to every child as --peers
  std::string secure;         // a keyring folder: every child gets --secure (its absolute path)
  std::string ros_namespace;  // every child's --namespace ("" = none)
};

/// Exit codes: 0 every process exited 0 and the mission ended (whatever its outcome), 1 a process
/// failed, was killed (other than by a --fault), a --fault never fired, or the mission timed out
/// globally, 2 bad arguments, scenario or fault spec.
int run_run(const RunOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
