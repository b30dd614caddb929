// `beliefguard watch`: a read-only participant on the status topic (as any ROS 2 node could be)
// that follows every replica's belief digest per step and says so when replicas diverge.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "transport_factory.hpp"

namespace beliefguard::cli {

struct WatchOptions {
  std::string dds = services::default_vendor();
  std::uint32_t domain = 0;
  std::string qos;  // default: deploy/qos/<vendor>.xml of the source tree
  bool loopback = false;
  std::string secure;         // a keyring folder: listen as the mission's `watch` identity
  std::string ros_namespace;  // the mission's --namespace
  // 0: until the world announces the end (then 2 s more for the last digests)
  std::uint32_t seconds = 0;
  std::uint32_t max_seconds = 3600;
  bool json = false;
};

/// 0 every step's digests agreed, 1 replicas diverged (each divergence printed as it is seen) or
/// nothing was heard, 2 bad arguments or the vendor failed to start.
int run_watch(const WatchOptions& options, std::ostream& out, std::ostream& err);

}  // namespace beliefguard::cli
