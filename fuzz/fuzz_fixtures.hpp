// The model a spec or a trace fuzz input is read against: a fixture of the CLI tests.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

#include "beliefguard/io/model_loader.hpp"

namespace beliefguard::fuzz {

/// A fixture of the CLI tests (tests/data/cli), parsed once: the model a spec or a trace is read
/// against. Aborts when it does not load, since then every input would test nothing.
inline const Mpomdp& fixture_model(const char* name) {
  try {
    static const std::string dir = BELIEFGUARD_TEST_DATA_DIR "/cli/";
    return *new Mpomdp(load_model(dir + name).model);  // lives as long as the process
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: cannot load fixture %s: %s\n", name, e.what());
    std::abort();
  }
}

}  // namespace beliefguard::fuzz
