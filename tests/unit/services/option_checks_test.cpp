// The options every command line shares: whole numbers refuse a sign, a space, another base and an
// overflow (CLI11 alone wraps "-1" into 18446744073709551615); files that must be files, and
// destinations that must take a write, each refused with the path and the reason.
#include "option_checks.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace beliefguard::services {
namespace {

namespace fs = std::filesystem;
constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();

std::string why_not(const std::string& text, std::uint64_t min = 0, std::uint64_t max = kMax) {
  std::string why;
  EXPECT_FALSE(parse_whole_number(text, min, max, &why)) << text;
  return why;
}

TEST(WholeNumber, TakesDecimalDigitsInRange) {
  EXPECT_EQ(parse_whole_number("0", 0, kMax), 0u);
  EXPECT_EQ(parse_whole_number("18446744073709551615", 0, kMax), kMax);
  EXPECT_EQ(parse_whole_number("010", 0, kMax), 10u) << "decimal, not octal";
  EXPECT_EQ(parse_whole_number("232", 0, 232), 232u);
}

TEST(WholeNumber, RefusesSignsOverflowAndOtherSpellings) {
  EXPECT_EQ(why_not("-1"),
            "'-1' is negative: expected a whole number from 0 to " + std::to_string(kMax));
  EXPECT_NE(why_not("18446744073709551616").find("is too large"), std::string::npos);
  EXPECT_NE(why_not("99999999999999999999999").find("is too large"), std::string::npos);
  EXPECT_NE(
      why_not("233", 0, 232).find("'233' is too large: expected a whole number from 0 to 232"),
      std::string::npos);
  EXPECT_NE(why_not("0", 1, 10).find("is too small"), std::string::npos);
  for (const char* text : {"+1", " 1", "1 ", "0x10", "1e3", "1.5", "one", ""})
    EXPECT_FALSE(parse_whole_number(text, 0, kMax)) << "'" << text << "'";
}

// What every executable declares through add_number_option: CLI11 must never see "-1" itself.
TEST(WholeNumber, AnOptionDeclaredWithItRefusesWhatCli11AloneWouldWrap) {
  const auto parse = [](std::vector<std::string> args) {
    CLI::App app{"test"};
    std::uint64_t seed = 1;
    std::uint32_t domain = 0;
    add_number_option(app, "--seed", seed, "seed");
    add_number_option(app, "--domain", domain, "domain", 0u, 232u);
    std::reverse(args.begin(), args.end());  // CLI11 takes them back to front
    app.parse(args);
    return std::pair{seed, domain};
  };
  EXPECT_EQ(parse({"--seed", "18446744073709551615", "--domain", "232"}),
            std::pair(kMax, std::uint32_t{232}));
  EXPECT_EQ(parse({"--seed", "010"}).first, 10u);
  EXPECT_THROW(parse({"--seed", "-1"}), CLI::ValidationError);
  EXPECT_THROW(parse({"--seed=-1"}), CLI::ValidationError);
  EXPECT_THROW(parse({"--seed", "18446744073709551616"}), CLI::ValidationError);
  EXPECT_THROW(parse({"--domain", "4294967296"}), CLI::ValidationError);
  EXPECT_THROW(parse({"--domain", "-0"}), CLI::ValidationError);
  try {
    parse({"--seed", "-1"});
  } catch (const CLI::ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("--seed: '-1' is negative"), std::string::npos)
        << e.what();
  }
}

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("option-checks-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(FileChecks, AFolderIsNotAFileAndSaysSo) {
  const fs::path dir = scratch("folder");
  const fs::path file = dir / "f.txt";
  std::ofstream(file) << "x";
  EXPECT_EQ(why_not_readable_file(file.string()), "");
  EXPECT_EQ(why_not_readable_file(dir.string()), dir.string() + " is a directory, not a file");
  EXPECT_EQ(why_not_readable_file((dir / "none").string()),
            (dir / "none").string() + " does not exist");
  EXPECT_EQ(why_not_writable_file(dir.string()), dir.string() + " is a directory, not a file");
  EXPECT_EQ(why_not_writable_file(file.string()), "");
  std::ifstream in(file);
  std::string kept;
  in >> kept;
  EXPECT_EQ(kept, "x") << "checking a destination must not truncate it";
  EXPECT_EQ(why_not_writable_file((dir / "new.svg").string()), "");
  EXPECT_FALSE(fs::exists(dir / "new.svg")) << "the check leaves nothing behind";
  EXPECT_NE(
      why_not_writable_file((dir / "no" / "new.svg").string()).find("is not an existing folder"),
      std::string::npos);
  EXPECT_EQ(why_not_writable_dir(dir.string()), "");
  EXPECT_EQ(why_not_writable_dir((dir / "a" / "b").string()), "");
  EXPECT_FALSE(fs::exists(dir / "a")) << "the check creates no folder";
  EXPECT_NE(why_not_writable_dir(file.string()).find("is a file"), std::string::npos);
  EXPECT_NE(why_not_writable_dir((file / "sub").string()).find("is a file"), std::string::npos);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".beliefguard-write-probe"), std::string::npos)
        << "a probe was left behind";
}

// Root writes through permission bits: the folder is made immutable instead (ext4, xfs), or the
// test says why it cannot run here.
TEST(FileChecks, AFolderThatTakesNoFileIsRefused) {
  const fs::path dir = scratch("read-only");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  const bool immutable = ::geteuid() == 0 &&
                         std::system(("chattr +i '" + dir.string() + "' 2>/dev/null").c_str()) == 0;
  if (std::ofstream(dir / "probe")) {
    fs::remove(dir / "probe");
    fs::permissions(dir, fs::perms::owner_all);
    GTEST_SKIP() << "cannot make a folder read-only here (root without chattr)";
  }
  EXPECT_NE(why_not_writable_dir(dir.string()).find(dir.string() + " is not writable ("),
            std::string::npos)
      << why_not_writable_dir(dir.string());
  EXPECT_NE(why_not_writable_dir((dir / "run").string()).find("cannot be created in"),
            std::string::npos);
  EXPECT_NE(why_not_writable_file((dir / "m.svg").string()).find("cannot be created ("),
            std::string::npos);
  if (immutable) (void)std::system(("chattr -i '" + dir.string() + "'").c_str());
  fs::permissions(dir, fs::perms::owner_all);
}

TEST(FileChecks, TheValidatorsRefuseAtParseTime) {
  const fs::path dir = scratch("validators");
  CLI::App app{"test"};
  std::string trace, svg, out;
  app.add_option("--trace", trace)->check(readable_file());
  app.add_option("--svg", svg)->check(writable_file());
  app.add_option("--out", out)->check(writable_dir());
  EXPECT_THROW(app.parse(std::vector<std::string>{dir.string(), "--trace"}), CLI::ValidationError);
  EXPECT_THROW(app.parse(std::vector<std::string>{dir.string(), "--svg"}), CLI::ValidationError);
  std::ofstream(dir / "file") << "";
  EXPECT_THROW(app.parse(std::vector<std::string>{(dir / "file").string(), "--out"}),
               CLI::ValidationError);
  EXPECT_NO_THROW(app.parse(std::vector<std::string>{(dir / "new").string(), "--out"}));
}

}  // namespace
}  // namespace beliefguard::services
