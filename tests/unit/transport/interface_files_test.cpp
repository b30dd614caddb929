// The wire contract is written three times: the .idl files fastddsgen and idlc read, the .msg files
// of the ROS 2 interface package, and the C++ messages the services use (messages.hpp). They must
// name the same fields, in the same order, with the same types; every topic of the table must have
// its .idl; and every message must be in the package's CMakeLists.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "beliefguard/transport/topics.hpp"

namespace beliefguard {
namespace {

namespace fs = std::filesystem;
const fs::path kMsgDir = fs::path(BELIEFGUARD_SOURCE_DIR) / "idl" / "beliefguard" / "msg";
const fs::path kMessagesHpp =
    fs::path(BELIEFGUARD_SOURCE_DIR) / "common/include/beliefguard/transport/messages.hpp";
const fs::path kRosMessagesHpp =
    fs::path(BELIEFGUARD_SOURCE_DIR) / "common/include/beliefguard/transport/ros_messages.hpp";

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

// IDL member types as a .msg spells them; another ROS 2 type by its name (pkg::msg::Name → Name).
std::string msg_type_of(const std::string& idl) {
  static const std::map<std::string, std::string> kPrimitive{
      {"uint8", "uint8"},  {"octet", "uint8"},   {"int8", "int8"},      {"uint32", "uint32"},
      {"int32", "int32"},  {"uint64", "uint64"}, {"double", "float64"}, {"float", "float32"},
      {"boolean", "bool"}, {"string", "string"}, {"int64", "int64"}};
  static const std::regex kSequence(R"(sequence\s*<\s*([\w:]+)\s*>)");
  static const std::regex kScoped(R"(\w+::msg::(\w+))");
  std::smatch m;
  if (std::regex_match(idl, m, kSequence)) return msg_type_of(m[1].str()) + "[]";
  if (std::regex_match(idl, m, kScoped)) return m[1].str();
  const auto it = kPrimitive.find(idl);
  return it == kPrimitive.end() ? "?" + idl : it->second;
}

Fields idl_fields(const fs::path& file) {
  const std::string text = without_comments(slurp(file), "//");
  const std::size_t open = text.find("struct");
  const std::size_t body = text.find('{', open);
  const std::size_t close = text.find('}', body);
  Fields out;
  static const std::regex kMember(R"(^\s*([\w:<>\s]+?)\s+(\w+)\s*;\s*$)");
  std::istringstream in(text.substr(body + 1, close - body - 1));
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, kMember)) out.emplace_back(msg_type_of(m[1].str()), m[2].str());
  }
  return out;
}

// A .msg's fields; another package's type by its name (builtin_interfaces/Time → Time).
Fields msg_fields(const fs::path& file) {
  Fields out;
  std::istringstream in(without_comments(slurp(file), "#"));
  static const std::regex kField(R"(^\s*(?:\w+/)?([\w\[\]]+)\s+(\w+)\s*$)");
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

// The C++ member types of messages.hpp and ros_messages.hpp as a .msg spells them; an enum class
// by its underlying type, a mirror of a ROS 2 type by its name (ros::Header → Header).
std::string msg_type_of_cpp(const std::string& cpp,
                            const std::map<std::string, std::string>& enums) {
  static const std::map<std::string, std::string> kPrimitive{
      {"std::uint8_t", "uint8"}, {"std::int8_t", "int8"},     {"std::uint32_t", "uint32"},
      {"std::int32_t", "int32"}, {"std::uint64_t", "uint64"}, {"std::int64_t", "int64"},
      {"double", "float64"},     {"float", "float32"},        {"bool", "bool"},
      {"std::string", "string"}};
  static const std::regex kVector(R"(std::vector<\s*([\w:]+)\s*>)");
  static const std::regex kMirror(R"((?:ros::)?([A-Z]\w*))");
  std::smatch m;
  if (std::regex_match(cpp, m, kVector)) return msg_type_of_cpp(m[1].str(), enums) + "[]";
  if (const auto e = enums.find(cpp); e != enums.end()) return msg_type_of_cpp(e->second, enums);
  if (const auto it = kPrimitive.find(cpp); it != kPrimitive.end()) return it->second;
  if (std::regex_match(cpp, m, kMirror)) return m[1].str();
  return "?" + cpp;
}

/// Each `struct <Name> { ... };` of messages.hpp and ros_messages.hpp: its data members in order
/// (not its constants).
std::map<std::string, Fields> cpp_messages() {
  const std::string text =
      without_comments(slurp(kMessagesHpp), "//") + without_comments(slurp(kRosMessagesHpp), "//");
  std::map<std::string, std::string> enums;
  static const std::regex kEnum(R"(enum\s+class\s+(\w+)\s*:\s*([\w:]+))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kEnum);
       it != std::sregex_iterator(); ++it)
    enums[(*it)[1]] = (*it)[2];
  std::map<std::string, Fields> out;
  static const std::regex kStruct(R"(struct\s+(\w+)\s*\{([^}]*)\};)");
  static const std::regex kMember(R"(^\s*([\w:<>\s]+?)\s+(\w+)\s*(=[^;]*)?;\s*$)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kStruct);
       it != std::sregex_iterator(); ++it) {
    Fields& fields = out[(*it)[1]];
    std::istringstream in((*it)[2].str());
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (line.find("static ") != std::string::npos || line.find("operator") != std::string::npos)
        continue;
      if (std::regex_match(line, m, kMember))
        fields.emplace_back(msg_type_of_cpp(m[1].str(), enums), m[2].str());
    }
  }
  return out;
}

/// "beliefguard::msg::dds_::Belief_" → idl/beliefguard/msg/Belief.idl.
fs::path idl_file_of(const std::string& type) {
  static const std::regex kType(R"((\w+)::msg::dds_::(\w+)_)");
  std::smatch m;
  if (!std::regex_match(type, m, kType)) return {};
  return fs::path(BELIEFGUARD_SOURCE_DIR) / "idl" / m[1].str() / "msg" / (m[2].str() + ".idl");
}

/// The C++ message of a topic: of the project's own types its short name, capitalised, + "Msg";
/// of ROS 2's its type's name + "Msg" (OccupancyGridMsg), but StatusMsg for std_msgs/String.
std::string cpp_message_of(const transport::TopicInfo& row) {
  static const std::regex kType(R"((\w+)::msg::dds_::(\w+)_)");
  std::smatch m;
  const std::string type = row.type;
  if (std::regex_match(type, m, kType) && m[1].str() != "beliefguard" && m[2].str() != "String")
    return m[2].str() + "Msg";
  std::string name = row.short_name;
  name[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
  return name + "Msg";
}

TEST(InterfaceFiles, EveryTopicsCppMessageHasItsIdlFields) {
  const std::map<std::string, Fields> cpp = cpp_messages();
  for (const transport::TopicInfo& row : transport::kTopics) {
    const fs::path idl = idl_file_of(row.type);
    ASSERT_TRUE(fs::exists(idl)) << row.name << ": no " << idl << " for type " << row.type;
    const auto it = cpp.find(cpp_message_of(row));
    ASSERT_NE(it, cpp.end()) << row.name << ": no struct " << cpp_message_of(row)
                             << " in messages.hpp";
    EXPECT_EQ(describe(idl_fields(idl)), describe(it->second))
        << idl.filename() << " and " << it->first << " in messages.hpp";
  }
}

TEST(InterfaceFiles, TheCppParserSeesEveryMemberAndItsType) {
  const std::map<std::string, Fields> cpp = cpp_messages();
  ASSERT_EQ(cpp.count("BeliefMsg"), 1u);
  EXPECT_EQ(describe(cpp.at("BeliefMsg")),
            "uint32 step; uint64 mission; int32 last_command; uint32 replica; uint32 cells; "
            "uint32 robots; float64[] values; uint64 digest; Time stamp; ");
  // An enum class travels as its underlying type.
  EXPECT_EQ(cpp.at("HeartbeatMsg")[2], (std::pair<std::string, std::string>("uint8", "state")));
}

// Every ROS 2 type the project writes (idl/<package>/msg/, String aside) has its C++ mirror in
// ros_messages.hpp with the same fields: ros::<Name>, or <Name>Msg for a topic's message.
TEST(InterfaceFiles, EveryRosTypeHasItsCppMirrorWithTheSameFields) {
  const std::map<std::string, Fields> cpp = cpp_messages();
  std::size_t compared = 0;
  for (const fs::directory_entry& e :
       fs::recursive_directory_iterator(fs::path(BELIEFGUARD_SOURCE_DIR) / "idl")) {
    const fs::path& idl = e.path();
    if (idl.extension() != ".idl" || idl.parent_path().parent_path().filename() == "beliefguard" ||
        idl.stem() == "String")
      continue;
    const std::string name = idl.stem().string();
    auto it = cpp.find(name + "Msg");
    if (it == cpp.end()) it = cpp.find(name);
    ASSERT_NE(it, cpp.end()) << idl << ": no struct " << name << " or " << name
                             << "Msg in ros_messages.hpp";
    const Fields fields = idl_fields(idl);
    ASSERT_FALSE(fields.empty()) << idl << ": no members found";
    EXPECT_EQ(describe(fields), describe(it->second)) << idl << " and " << it->first;
    ++compared;
  }
  EXPECT_EQ(compared, 18u);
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
