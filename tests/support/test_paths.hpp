// Where tests find their inputs: the project's own fixtures (tests/data) and the real problem
// files in ../shared/data, which may be absent (tests then skip, saying so).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace beliefguard::testing {

inline std::filesystem::path project_data_dir() { return BELIEFGUARD_TEST_DATA_DIR; }

/// ../shared/data beside the checkout, or $BELIEFGUARD_SHARED_DATA; empty when neither exists.
inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("BELIEFGUARD_SHARED_DATA"); env != nullptr && *env != '\0') {
    if (std::filesystem::is_directory(env)) return env;
    return {};
  }
  const std::filesystem::path p = BELIEFGUARD_SHARED_DATA_DIR;
  return std::filesystem::is_directory(p) ? p : std::filesystem::path{};
}

}  // namespace beliefguard::testing

/// Skips the current test when ../shared/data is missing.
#define BELIEFGUARD_REQUIRE_SHARED_DATA(dir_var)                                   \
  const std::filesystem::path dir_var = ::beliefguard::testing::shared_data_dir(); \
  if (dir_var.empty())                                                             \
  GTEST_SKIP() << "../shared/data not found (set BELIEFGUARD_SHARED_DATA): "       \
                  "conformance over the real problem files skipped"
