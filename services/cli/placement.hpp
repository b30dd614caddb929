// Multi-host runs of `beliefguard run`: which Linux network namespace (host) each child process
// starts in, read from a placement file (deploy/netns/netns.sh placement PREFIX writes one).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace beliefguard::cli {

/// process name (world, planner, arbiter, belief-<k>, agent-<robot>) → network namespace.
struct Placement {
  std::string file;
  std::map<std::string, std::string> netns;
};

/// Lines "PROCESS NAMESPACE"; blank lines and # comments skipped. Throws std::runtime_error naming
/// FILE:LINE and the value on a malformed line, a process placed twice or a namespace that does not
/// exist.
Placement read_placement(const std::string& path);

/// Prefixes `argv` with `ip netns exec NAMESPACE` (ip execs the child, so its pid, signals and exit
/// code are the child's own). Throws std::runtime_error when the file places no host for `process`.
void place(const Placement& placement, const std::string& process, std::vector<std::string>& argv);

}  // namespace beliefguard::cli
