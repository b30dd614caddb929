// A team of ten (issue 13) as real processes: ten agent processes, two replicas, 9 765 625 joint
// actions decided by the factored search, 1000 steps, on every vendor setup; the replica that owns
// the belief is killed at step 300 and the mission does not change. Labelled `teams`: about 30 s
// each optimised, left out of the sanitizer run.
#include <gtest/gtest.h>

#include <string>

#include "run_is_simulate.hpp"

namespace beliefguard {
namespace {

const std::string kTeamOfTen =
    std::string(BELIEFGUARD_SOURCE_DIR) + "/deploy/scenarios/subt-team-10.yaml";
TEST(TeamOfTen, FastDds) {
  testing::expect_run_is_simulate("fastdds", 190, 1, 2, "--fault kill:belief-0@step=300",
                                  kTeamOfTen);
}
TEST(TeamOfTen, CycloneDds) {
  testing::expect_run_is_simulate("cyclonedds", 191, 1, 2, "--fault kill:belief-0@step=300",
                                  kTeamOfTen);
}
TEST(TeamOfTen, Mixed) {
  testing::expect_run_is_simulate("mixed", 192, 1, 2, "--fault kill:belief-0@step=300", kTeamOfTen);
}

}  // namespace
}  // namespace beliefguard
