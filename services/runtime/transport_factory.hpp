// Opens the vendor transport a process was asked for. The only service code that knows whether this
// build has DDS: without the beliefguard_dds library it refuses with a clear error (fail closed).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "beliefguard/transport/transport.hpp"
#include "beliefguard/transport/vendors.hpp"

namespace beliefguard::services {

/// A registered vendor's name (transport/vendors.hpp); throws transport::TransportError for any
/// other name, when this build has no DDS transport, or when the vendor fails to start.
std::unique_ptr<transport::Transport> open_transport(const std::string& vendor,
                                                     const transport::TransportOptions& options);
/// Whether this build can open a DDS transport at all.
bool dds_available();

/// The registered vendors (empty without DDS).
std::vector<transport::Vendor> registered_vendors();
/// The registered vendors' names, the first the default (empty without DDS).
std::vector<std::string> vendor_names();
/// The vendor a process runs on unless told otherwise ("" without DDS).
std::string default_vendor();
/// What `run --dds` and `soak --dds` take: each vendor, then "mixed" (empty without DDS).
std::vector<std::string> deployment_names();
/// The deployment of that name; nullopt for any other.
std::optional<transport::Deployment> find_deployment(const std::string& name);
/// "a | b | c", for help texts and errors.
std::string one_of(const std::vector<std::string>& names);

}  // namespace beliefguard::services
