// The Fast DDS 2.9 transport: one participant per process, a writer for every topic and a reader
// per subscribed topic, QoS from the XML profile file. Vendor headers stay in the .cpp.
#pragma once

#include <memory>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::transport {

/// Its name in the vendor registry (vendors.cpp) and on the command line.
inline constexpr const char* kFastDdsName = "fastdds";

/// Throws TransportError when the profile file or a vendor call fails.
std::unique_ptr<Transport> make_fastdds_transport(const TransportOptions& options);

}  // namespace beliefguard::transport
