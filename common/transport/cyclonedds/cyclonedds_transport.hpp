// The Cyclone DDS 0.10 transport (C API): one participant per process, a writer for every topic and
// a reader per subscribed topic, configuration and QoS from the Cyclone profile file. Vendor
// headers stay in the .cpp.
#pragma once

#include <memory>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport {

/// Its name in the vendor registry (vendors.cpp) and on the command line.
inline constexpr const char* kCycloneDdsName = "cyclonedds";

/// Throws TransportError when the profile file or a vendor call fails.
std::unique_ptr<Transport> make_cyclonedds_transport(const TransportOptions& options);

}  // namespace beliefguard::transport
