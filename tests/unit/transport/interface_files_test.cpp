// The wire contract is written twice, for two toolchains: the .idl files fastddsgen and idlc read,
// and the .msg files of the ROS 2 interface package. They must name the same fields, in the same
// order, with the same types; and every message must be in the package's CMakeLists.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace beliefguard {
namespace {

namespace fs = std::filesystem;
const fs::path kMsgDir = fs::path(BELIEFGUARD_SOURCE_DIR) / "idl" / "beliefguard" / "msg";

using Fields = std::vector<std::pair<std::string, std::string>>;  // (type in .msg spelling, name)

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string without_comments(const std::string& text, const std::string& marker) {
  std::istringstream in(text);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const std::size_t at = line.find(marker);
    out += (at == std::string::npos ? line : line.substr(0, at)) + "\n";
  }
  return out;
}

// IDL member types as a .msg spells them.
std::string msg_type_of(const std::string& idl) {
  static const std::map<std::string, std::string> kPrimitive{
      {"uint8", "uint8"},    {"uint32", "uint32"}, {"int32", "int32"},   {"uint64", "uint64"},
      {"double", "float64"}, {"boolean", "bool"},  {"string", "string"}, {"int64", "int64"}};
  static const std::regex kSequence(R"(sequence\s*<\s*(\w+)\s*>)");
  std::smatch m;
  if (std::regex_match(idl, m, kSequence)) return msg_type_of(m[1].str()) + "[]";
  const auto it = kPrimitive.find(idl);
  return it == kPrimitive.end() ? "?" + idl : it->second;
}

Fields idl_fields(const fs::path& file) {
  const std::string text = without_comments(slurp(file), "//");
  const std::size_t open = text.find("struct");
  const std::size_t body = text.find('{', open);
  const std::size_t close = text.find('}', body);
  Fields out;
  static const std::regex kMember(R"(^\s*([\w<>\s]+?)\s+(\w+)\s*;\s*$)");
  std::istringstream in(text.substr(body + 1, close - body - 1));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, kMember)) out.emplace_back(msg_type_of(m[1].str()), m[2].str());
  }
  return out;
}

Fields msg_fields(const fs::path& file) {
  Fields out;
  std::istringstream in(without_comments(slurp(file), "#"));
  static const std::regex kField(R"(^\s*([\w\[\]]+)\s+(\w+)\s*$)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, kField)) out.emplace_back(m[1].str(), m[2].str());
  }
  return out;
}

std::string describe(const Fields& f) {
  std::string out;
  for (const auto& [type, name] : f) out += type + " " + name + "; ";
  return out;
}

TEST(InterfaceFiles, EveryIdlStructHasAMsgTwinWithTheSameFields) {
  std::size_t compared = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(kMsgDir)) {
    if (e.path().extension() != ".idl") continue;
    const fs::path msg = fs::path(e.path()).replace_extension(".msg");
    ASSERT_TRUE(fs::exists(msg)) << e.path() << " has no .msg twin";
    const Fields idl = idl_fields(e.path());
    ASSERT_FALSE(idl.empty()) << e.path() << ": no members found";
    EXPECT_EQ(describe(idl), describe(msg_fields(msg)))
        << e.path().filename() << " and " << msg.filename();
    ++compared;
  }
  EXPECT_GE(compared, 6u);
}

TEST(InterfaceFiles, EveryMsgIsInThePackagesCMakeLists) {
  const std::string cmake = slurp(kMsgDir.parent_path() / "CMakeLists.txt");
  for (const fs::directory_entry& e : fs::directory_iterator(kMsgDir)) {
    if (e.path().extension() != ".msg") continue;
    EXPECT_NE(cmake.find("\"msg/" + e.path().filename().string() + "\""), std::string::npos)
        << e.path().filename() << " is not in rosidl_generate_interfaces";
  }
}

TEST(InterfaceFiles, TheComparisonSeesADifference) {
  // The parsers read what they should: a renamed or retyped field would be caught.
  const Fields idl = idl_fields(kMsgDir / "Command.idl");
  Fields msg = msg_fields(kMsgDir / "Command.msg");
  ASSERT_EQ(describe(idl), describe(msg));
  ASSERT_FALSE(msg.empty());
  msg.front().first = "int64";
  EXPECT_NE(describe(idl), describe(msg));
  EXPECT_EQ(msg_type_of("sequence<double>"), "float64[]");
}

}  // namespace
}  // namespace beliefguard
