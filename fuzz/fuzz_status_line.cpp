// libFuzzer target: status lines (read_status), as the arbiter, the launcher and `watch` read the
// status topic. A line is refused with a reason or read as one that write_status writes back as the
// same text's meaning.
#include "beliefguard/transport/receipt.hpp"
#include "beliefguard/transport/status_line.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace beliefguard;
  namespace svc = beliefguard::transport;
  const transport::StatusMsg message{std::string(fuzz::as_text(data, size))};
  // What receipt would drop never reaches read_status; read it anyway: the reader must not trust
  // the transport to have checked.
  (void)transport::validate(message);
  std::string why;
  const std::optional<svc::StatusLine> line = svc::read_status(message, &why);
  if (!line) {
    fuzz::require(!why.empty(), "a refused line says why");
    fuzz::require_good_message(why);
    return 0;
  }
  const std::optional<svc::StatusLine> again = svc::read_status(svc::write_status(*line));
  fuzz::require(again.has_value() && *again == *line, "written back as read");
  return 0;
}
