// libFuzzer target: the trace reader as `beliefguard filter` drives it: each data line's fields
// read as a joint action and a joint observation of a model (the first byte picks the CLI tests'
// tiger or relay), then the belief update. Errors are InputErrors or ImpossibleObservation.
#include <sstream>

#include "beliefguard/belief/belief_filter.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_support.hpp"
#include "trace_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace beliefguard;
  static const Mpomdp& tiger = fuzz::fixture_model("tiger.pomdp");
  static const Mpomdp& relay = fuzz::fixture_model("relay.dpomdp");
  if (size == 0) return 0;
  const Mpomdp& m = (data[0] & 1) != 0 ? relay : tiger;
  std::istringstream in(std::string(fuzz::as_text(data + 1, size - 1)));
  cli::TraceReader reader(in, "fuzz.trace");
  Belief b = m.start;
  try {
    while (const std::optional<cli::TraceLine> line = reader.next()) {
      fuzz::require(line->line > 0 && !line->fields.empty(), "a data line has fields");
      if (line->fields.size() < 2) continue;
      std::string why;
      const std::optional<std::size_t> a = m.find_joint_action(line->fields[0], &why);
      if (!a) {
        fuzz::require_good_message(why);
        continue;
      }
      const std::optional<std::size_t> z = m.find_joint_observation(line->fields[1], &why);
      if (!z) {
        fuzz::require_good_message(why);
        continue;
      }
      fuzz::require(*a < m.num_joint_actions() && *z < m.num_joint_observations(), "in range");
      try {
        b = update(m, b, *a, *z);
      } catch (const ImpossibleObservation&) {
        b = m.start;
      }
    }
  } catch (const InputError& e) {
    fuzz::require_good_message(e.what());
  }
  return 0;
}
