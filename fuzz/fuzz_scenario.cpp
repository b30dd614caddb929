// libFuzzer target: the grid scenario reader (YAML), including the grid model it validates.
#include "beliefguard/config/scenario.hpp"
#include "beliefguard/model/diagnostic.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace beliefguard;
  const std::string text(fuzz::as_text(data, size));
  try {
    const GridScenario scenario = parse_scenario(text, "fuzz-scenario.yaml");
    fuzz::require(!scenario.params.robots.empty(), "a scenario has robots");
  } catch (const InputError& e) {
    fuzz::require_good_message(e.what());
  }
  return 0;
}
