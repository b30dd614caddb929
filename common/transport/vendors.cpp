// The vendor registry: adding a vendor is its folder beside fastdds/ and cyclonedds/ (a factory
// and its name), one row below, and its sources in CMakeLists.txt.
#include "beliefguard/transport/vendors.hpp"

#include "cyclonedds/cyclonedds_transport.hpp"
#include "fastdds/fastdds_transport.hpp"

namespace beliefguard::transport {

const std::vector<Vendor>& vendors() {
  static const std::vector<Vendor> kRegistered = {
      {kFastDdsName, &make_fastdds_transport, 1},
      {kCycloneDdsName, &make_cyclonedds_transport, 0},
  };
  return kRegistered;
}

std::vector<Deployment> deployments() {
  std::vector<Deployment> out;
  for (const Vendor& v : vendors()) out.push_back({v.name, v.name, v.name});
  if (vendors().size() >= 2) out.push_back({"mixed", vendors()[0].name, vendors()[1].name});
  return out;
}

std::unique_ptr<Transport> make_transport(const std::string& vendor,
                                          const TransportOptions& options) {
  std::string known;
  for (const Vendor& v : vendors()) {
    if (vendor == v.name) return v.make(options);
    known += (known.empty() ? "" : " | ") + std::string(v.name);
  }
  throw TransportError("unknown DDS vendor \"" + vendor + "\" (expected " + known + ")");
}

}  // namespace beliefguard::transport
