// make_transport: the run-time vendor choice (--dds fastdds|cyclonedds) for every process.
// Lives in beliefguard_dds so that only processes that link both vendors can ask for one.
#include "cyclonedds/cyclonedds_transport.hpp"
#include "fastdds/fastdds_transport.hpp"

namespace beliefguard::transport {

std::unique_ptr<Transport> make_transport(const std::string& vendor,
                                          const TransportOptions& options) {
  if (vendor == "fastdds") return make_fastdds_transport(options);
  if (vendor == "cyclonedds") return make_cyclonedds_transport(options);
  throw TransportError("unknown DDS vendor \"" + vendor + "\" (expected fastdds or cyclonedds)");
}

}  // namespace beliefguard::transport
