// open_transport: make_transport when the DDS library was built, a clear refusal otherwise.
#include "transport_factory.hpp"

#include <algorithm>

namespace beliefguard::services {

bool dds_available() {
#ifdef BELIEFGUARD_HAVE_DDS
  return true;
#else
  return false;
#endif
}

namespace {
std::vector<transport::Deployment> registered_deployments() {
#ifdef BELIEFGUARD_HAVE_DDS
  return transport::deployments();
#else
  return {};
#endif
}
}  // namespace

std::vector<transport::Vendor> registered_vendors() {
#ifdef BELIEFGUARD_HAVE_DDS
  return transport::vendors();
#else
  return {};
#endif
}

std::vector<std::string> vendor_names() {
  std::vector<std::string> out;
  for (const transport::Vendor& v : registered_vendors()) out.emplace_back(v.name);
  return out;
}

std::string default_vendor() {
  const std::vector<std::string> names = vendor_names();
  return names.empty() ? std::string() : names.front();
}

std::vector<std::string> deployment_names() {
  std::vector<std::string> out;
  for (const transport::Deployment& d : registered_deployments()) out.push_back(d.name);
  return out;
}

std::optional<transport::Deployment> find_deployment(const std::string& name) {
  for (const transport::Deployment& d : registered_deployments())
    if (d.name == name) return d;
  return std::nullopt;
}

std::string one_of(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : " | ") + n;
  return out.empty() ? "(no DDS vendor in this build)" : out;
}

std::unique_ptr<transport::Transport> open_transport(const std::string& vendor,
                                                     const transport::TransportOptions& options) {
  const std::vector<std::string> names = vendor_names();
  if (!names.empty() && std::find(names.begin(), names.end(), vendor) == names.end())
    throw transport::TransportError("--dds " + vendor + ": expected " + one_of(names));
#ifdef BELIEFGUARD_HAVE_DDS
  return transport::make_transport(vendor, options);
#else
  (void)options;
  throw transport::TransportError(
      "--dds " + vendor +
      ": this build has no DDS transport (the beliefguard_dds library was not "
      "configured); install Fast DDS / Cyclone DDS and rebuild");
#endif
}

}  // namespace beliefguard::services
