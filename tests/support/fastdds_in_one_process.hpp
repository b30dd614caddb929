// Several Fast DDS participants in one test process: without intraprocess delivery, as separate
// processes would be (Fast DDS 2.9 deadlocks now and then otherwise:
// deploy/qos/fastdds_library.xml). Set by a static initialiser, before any participant; the test
// defines BELIEFGUARD_QOS_DIR.
#pragma once

#include <cstdlib>

namespace beliefguard::testing {

inline const bool kFastDdsInOneProcess = [] {
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", BELIEFGUARD_QOS_DIR "/fastdds_library.xml", 0);
  return true;
}();

}  // namespace beliefguard::testing
