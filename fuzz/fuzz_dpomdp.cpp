// libFuzzer target: the MADP `.dpomdp` parser. Any input is refused with an InputError naming
// FILE:LINE:COL or loads as a model whose rows are distributions; nothing else may happen.
#include "fuzz_model_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  beliefguard::fuzz::check_model_parse(beliefguard::parse_dpomdp, data, size);
  return 0;
}
