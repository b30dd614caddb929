// Opens the vendor transport a process was asked for. The only service code that knows whether this
// build has DDS: without the beliefguard_dds library it refuses with a clear error (fail closed).
#pragma once

#include <memory>
#include <string>

#include "beliefguard/transport/transport.hpp"

namespace beliefguard::services {

/// "fastdds" | "cyclonedds"; throws transport::TransportError for any other name, when this build
/// has no DDS transport, or when the vendor fails to start.
std::unique_ptr<transport::Transport> open_transport(const std::string& vendor,
                                                     const transport::TransportOptions& options);
/// Whether this build can open a DDS transport at all.
bool dds_available();

}  // namespace beliefguard::services
