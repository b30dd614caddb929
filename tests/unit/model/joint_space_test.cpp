// Mixed-radix joint indices: first agent most significant (MADP's convention).
#include "beliefguard/model/joint_space.hpp"

#include <gtest/gtest.h>

namespace beliefguard {
namespace {

TEST(JointSpace, FirstAgentIsMostSignificant) {
  const JointSpace space({2, 3, 4});
  EXPECT_EQ(space.size(), 24u);
  const std::vector<std::size_t> parts{1, 2, 3};
  EXPECT_EQ(space.compose(parts), (1u * 3 + 2) * 4 + 3);
  EXPECT_EQ(space.component(23, 0), 1u);
  EXPECT_EQ(space.component(23, 1), 2u);
  EXPECT_EQ(space.component(23, 2), 3u);
}

TEST(JointSpace, DecomposeInvertsCompose) {
  const JointSpace space({3, 1, 5});
  for (std::size_t j = 0; j < space.size(); ++j) EXPECT_EQ(space.compose(space.decompose(j)), j);
}

TEST(JointSpace, SingleAgentIsIdentity) {
  const JointSpace space({7});
  for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(space.decompose(j), std::vector<std::size_t>{j});
}

}  // namespace
}  // namespace beliefguard
