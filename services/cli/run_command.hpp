// `beliefguard run`: the distributed mission — every service as its own OS process over DDS on
// loopback, the outcome, logs, decision log and mission picture in --out; never hangs.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace beliefguard::cli {

struct RunOptions {
  std::string scenario;                // default: deploy/scenarios/subt-12x12.yaml
  std::uint64_t seed = 1;
  std::string dds = "fastdds";         // fastdds | cyclonedds | mixed (agents Fast DDS, the rest Cyclone DDS)
  std::uint32_t replicas = 1;
  std::uint32_t domain = 0;
  std::string out_dir = "beliefguard-run";
  bool json = false;
  std::string algorithm = "filter";    // filter | greedy | per-agent
  std::uint32_t step_timeout_ms = 5000;
  std::uint32_t timeout_s = 600;       // the whole mission, start-up included
  std::string qos_dir;                 // default: deploy/qos of the source tree
  // Multi-host (deploy/netns): each child in its host's network namespace, no --loopback; peers: unicast discovery.
  std::string placement;               // file of "PROCESS NAMESPACE" lines ("" = every process on loopback)
  std::string peers;                   // A,B,… passed to every child as --peers
};

/// Exit codes: 0 every process exited 0 and the mission ended (whatever its outcome), 1 a process
/// failed, was killed or the mission timed out globally, 2 bad arguments or scenario.
int run_run(const RunOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
