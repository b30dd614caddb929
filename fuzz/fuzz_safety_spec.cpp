// libFuzzer target: the safety-spec reader. The first byte picks the model the spec is read
// against (the CLI tests' one-agent tiger or two-agent relay), the rest is the YAML text.
#include "beliefguard/config/safety_spec.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace beliefguard;
  static const Mpomdp& tiger = fuzz::fixture_model("tiger.pomdp");
  static const Mpomdp& relay = fuzz::fixture_model("relay.dpomdp");
  if (size == 0) return 0;
  const Mpomdp& model = (data[0] & 1) != 0 ? relay : tiger;
  const std::string text(fuzz::as_text(data + 1, size - 1));
  try {
    const SafetySpec spec = parse_safety_spec(text, "fuzz-spec.yaml", model);
    fuzz::require(spec.alpha0 > 0.0 && spec.alpha0 < 1.0, "alpha in (0, 1)");
    for (const Algorithm a : {Algorithm::kGreedy, Algorithm::kPerAgent, Algorithm::kFilter}) {
      try {
        for (const NamedBarrier& c : constraints_for(spec, a, "fuzz-spec.yaml"))
          (void)c.barrier.evaluate(model.start);
      } catch (const InputError& e) {
        fuzz::require_good_message(e.what());
      }
    }
    if (spec.fallback) fuzz::require(*spec.fallback < model.num_joint_actions(), "fallback");
  } catch (const InputError& e) {
    fuzz::require_good_message(e.what());
  }
  return 0;
}
