// open_transport: make_transport when the DDS library was built, a clear refusal otherwise.
#include "transport_factory.hpp"

namespace beliefguard::services {

bool dds_available() {
#ifdef BELIEFGUARD_HAVE_DDS
  return true;
#else
  return false;
#endif
}

std::unique_ptr<transport::Transport> open_transport(const std::string& vendor,
                                                     const transport::TransportOptions& options) {
  if (vendor != "fastdds" && vendor != "cyclonedds")
    throw transport::TransportError("--dds " + vendor + ": expected fastdds or cyclonedds");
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
