// The DDS vendors a build can open, registered in one place (common/transport/vendors.cpp), and
// the deployments the launcher offers over them. Nothing outside that file and the vendor folders
// spells a vendor's name: the command line, the launcher and the bench take them from here.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport {

/// One vendor: the name `--dds` takes (and deploy/qos/<name>.xml is named by), its factory, and
/// its handshake rank. Under DDS Security the participant with the lower GUID starts the
/// handshake, and a Fast DDS 2.9 start is not understood by Cyclone DDS 0.10 (it proposes a DH key
/// agreement Cyclone cannot parse; docs/security.md): a lower-ranked vendor's certificates get
/// subjects whose GUIDs sort below every higher-ranked vendor's (services/runtime/keyring.hpp).
struct Vendor {
  const char* name;
  std::unique_ptr<Transport> (*make)(const TransportOptions& options);
  unsigned handshake_rank;
};

/// Every registered vendor, in registration order; the first is the default.
const std::vector<Vendor>& vendors();

/// Which vendor each kind of process of a mission runs on.
struct Deployment {
  std::string name;      // what `run --dds` takes
  std::string agents;    // the robots' processes
  std::string services;  // the world, replicas, planner and arbiter
};

/// Each vendor alone, then "mixed": the robots on the first registered vendor, everything else on
/// the second, so every agent ↔ service hop crosses vendors (the interoperation case).
std::vector<Deployment> deployments();

}  // namespace beliefguard::transport
