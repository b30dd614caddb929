// Resource bounds of the model readers (issue 11, item 5): every hostile input here was seen to
// cost gigabytes, an out-of-memory kill or minutes; each must be refused quickly, naming FILE:LINE
// and the limit. Huge inputs are generated here; the small ones live in tests/data/fuzz.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "beliefguard/io/model_loader.hpp"

namespace beliefguard {
namespace {

const std::string kFuzzData = std::string(BELIEFGUARD_TEST_DATA_DIR) + "/fuzz/";

// The error of parsing `text`, and that it came within `seconds` (a generous bound: the sanitizer
// build is ~20× slower than release, where each of these takes milliseconds).
template <typename Parse>
std::string error_of(Parse parse, double seconds = 20.0) {
  const auto start = std::chrono::steady_clock::now();
  try {
    (void)parse();
  } catch (const InputError& e) {
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    EXPECT_LT(took.count(), seconds) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

const char* kPreamble = "discount: 0.9\nvalues: reward\nstates: 60\nactions: 10\nobservations: 2\n";

// 170 KB that repeat `T: * : * : * 1.0`: each line stores |A|·|Q|² = 36 000 entries. It took
// 2.1 GB and 10 s before "model too large"; now the memory limit stops it within a few hundred
// lines, at the line that passes it.
TEST(InputBounds, RepeatedWildcardsStopAtTheMemoryLimitAndItsLine) {
  std::string text = kPreamble;
  for (int i = 0; i < 10000; ++i) text += "T: * : * : * 1.0\n";
  ASSERT_GT(text.size(), 170'000u);
  const ModelLimits limits{std::size_t{64} << 20};
  const std::string e = error_of([&] { return parse_pomdp(text, "wild.pomdp", limits); });
  // 64 MB at 72 bytes an entry is 932 067 entries: the 26th line's 36 000 pass it (line 5 + 26).
  EXPECT_EQ(e.rfind("wild.pomdp:31:1: error: model too large: the entries written up to here", 0),
            0u)
      << e;
  EXPECT_NE(e.find("the model memory limit of 64 MB (BELIEFGUARD_MAX_MODEL_MB)"), std::string::npos)
      << e;
}

TEST(InputBounds, TheDefaultLimitStopsTheSameFile) {
  std::string text = kPreamble;
  for (int i = 0; i < 10000; ++i) text += "T: * : * : * 1.0\n";
  const std::string e = error_of([&] { return parse_pomdp(text, "wild.pomdp"); }, 120.0);
  EXPECT_NE(e.find("model too large"), std::string::npos) << e;
  EXPECT_NE(e.find("the model memory limit of 512 MB"), std::string::npos) << e;
}

// `states: 10000000` with an identity T in a 160 KB file was accepted at 1.9 GB: its names and
// per-state rows alone pass the default limit, so it is refused at the count, before they exist.
TEST(InputBounds, TenMillionStatesAreRefusedAtTheirCount) {
  std::string text =
      "discount: 0.9\nvalues: reward\nstates: 10000000\nactions: a\nobservations: o\n"
      "T: a identity\nO: a uniform\n";
  text += "# " + std::string(160'000, 'x') + "\n";
  const std::string e = error_of([&] { return parse_pomdp(text, "big.pomdp"); }, 2.0);
  EXPECT_EQ(e.rfind("big.pomdp:3:9: error: model too large: 10000000 states need more than the "
                    "model memory limit of 512 MB",
                    0),
            0u)
      << e;
}

// Held proportional to its size: the same shape with 20 000 states loads; a limit below what its
// states need refuses it at their count, and one below what its states x actions need at the first
// entry, where the builder would make their rows.
TEST(InputBounds, TheLimitIsConfigurable) {
  const std::string text =
      "discount: 0.9\nvalues: reward\nstates: 20000\nactions: a\nobservations: o\n"
      "T: a identity\nO: a uniform\n";
  const LoadedModel loaded = parse_pomdp(text, "id.pomdp");
  EXPECT_EQ(loaded.model.num_states(), 20000u);
  EXPECT_EQ(loaded.model.transitions[0].nonZeros(), 20000);
  const ModelLimits one_mb{std::size_t{1} << 20};
  const std::string e = error_of([&] { return parse_pomdp(text, "id.pomdp", one_mb); });
  EXPECT_EQ(e,
            "id.pomdp:3:9: error: model too large: 20000 states need more than the model "
            "memory limit of 1 MB (BELIEFGUARD_MAX_MODEL_MB)");
  const std::string wide =
      "discount: 0.9\nvalues: reward\nstates: 100\nactions: 5000\nobservations: o\n"
      "T: * uniform\nO: * uniform\n";
  const std::string e2 = error_of([&] { return parse_pomdp(wide, "wide.pomdp", one_mb); });
  EXPECT_EQ(e2,
            "wide.pomdp:6:1: error: model too large: 100 states x 5000 joint actions need "
            "about 28 MB, more than the model memory limit of 1 MB (BELIEFGUARD_MAX_MODEL_MB)");
}

TEST(InputBounds, TheEnvironmentSetsTheLimitOfLoadModel) {
  ASSERT_EQ(setenv("BELIEFGUARD_MAX_MODEL_MB", "3", 1), 0);
  EXPECT_EQ(model_limits_from_environment().max_bytes, std::size_t{3} << 20);
  ASSERT_EQ(setenv("BELIEFGUARD_MAX_MODEL_MB", "lots", 1), 0);
  const std::string e = error_of([] { return model_limits_from_environment(); });
  EXPECT_EQ(e,
            "BELIEFGUARD_MAX_MODEL_MB: error: expected a whole number of MB in 1..16777216, "
            "found 'lots'");
  ASSERT_EQ(unsetenv("BELIEFGUARD_MAX_MODEL_MB"), 0);
  EXPECT_EQ(model_limits_from_environment().max_bytes, ModelLimits::kDefaultMaxBytes);
}

// /dev/zero never ends: it is refused at its first byte, a NUL, not read into memory.
TEST(InputBounds, DevZeroIsNotAModel) {
  const std::string e = error_of([] { return load_model("/dev/zero"); }, 2.0);
  EXPECT_EQ(e.rfind("/dev/zero:1:1: error: NUL byte: a file is text", 0), 0u) << e;
}

TEST(InputBounds, AFileLargerThanTheLimitIsRefusedWhileReading) {
  const std::string path = ::testing::TempDir() + "/large.pomdp";
  {
    std::ofstream out(path, std::ios::binary);
    out << "# " << std::string(3 << 20, 'x') << "\n";
  }
  const std::string e =
      error_of([&] { return load_model(path, ModelLimits{std::size_t{1} << 20}); });
  EXPECT_EQ(e.rfind(path + ": error: larger than the model memory limit of 1 MB", 0), 0u) << e;
  std::remove(path.c_str());
}

// A 5 MB token was echoed whole into the message: both parsers cut it to a few dozen characters.
TEST(InputBounds, HugeTokensAreCutInMessages) {
  const std::string token(5 << 20, 'q');
  const std::string pomdp =
      "discount: 0.9\nvalues: reward\nstates: a b\nactions: x\nobservations: o\nT: x : " + token +
      " : a 1.0\n";
  const std::string e1 = error_of([&] { return parse_pomdp(pomdp, "t.pomdp"); });
  EXPECT_LT(e1.size(), 200u);
  EXPECT_NE(
      e1.find("t.pomdp:6:8: error: unknown state 'qqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqqq...'"),
      std::string::npos)
      << e1;
  const std::string dpomdp = "agents: 2\ndiscount: 0.9\nvalues: reward\nstates: " + token + "\n";
  const std::string e2 = error_of([&] { return parse_dpomdp(dpomdp, "t.dpomdp"); });
  EXPECT_LT(e2.size(), 300u) << e2.substr(0, 300);
}

// Found by fuzz_pomdp: a name that is not UTF-8 was copied into the message raw.
TEST(InputBounds, BytesThatAreNotUtf8AreEscapedInMessages) {
  const std::string e =
      error_of([] { return load_model(kFuzzData + "pomdp-token-not-utf8.pomdp"); });
  EXPECT_NE(e.find(":6:8: error: unknown state '\\xff\\xfe'"), std::string::npos) << e;
}

TEST(Excerpt, KeepsUtf8CutsLongTextEscapesTheRest) {
  EXPECT_EQ(excerpt("states ≥ 0.95"), "states ≥ 0.95");
  EXPECT_EQ(excerpt(std::string(50, 'a'), 4), "aaaa...");
  EXPECT_EQ(excerpt("a\tb\x7f"), "a\\x09b\\x7f");
  EXPECT_EQ(excerpt("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(excerpt("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(excerpt("\xe2\x89"), "\\xe2\\x89");           // cut short
  EXPECT_EQ(excerpt("\xf0\x9f\x98\x80"), "\xf0\x9f\x98\x80");
  EXPECT_EQ(quote("x"), "'x'");
}

}  // namespace
}  // namespace beliefguard
