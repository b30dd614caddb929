#include "beliefguard/model/mpomdp.hpp"

#include <charconv>

#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard {
namespace {

template <typename NamesOf>
std::string joint_name(const JointSpace& space, std::size_t joint, NamesOf names_of) {
  std::string out;
  const std::vector<std::size_t> parts = space.decompose(joint);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += ',';
    out += names_of(i)[parts[i]];
  }
  return out;
}

std::optional<std::size_t> parse_unsigned(std::string_view text) {
  if (text.empty()) return std::nullopt;
  for (char c : text)
    if (c < '0' || c > '9') return std::nullopt;
  std::size_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<std::size_t> find_name(const std::vector<std::string>& names, std::string_view text) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == text) return i;
  if (const std::optional<std::size_t> index = parse_unsigned(text); index && *index < names.size())
    return index;
  return std::nullopt;
}

// "a,b,c" (names or per-agent indices, one per agent) or a bare joint index.
template <typename NamesOf>
std::optional<std::size_t> find_joint(const JointSpace& space,
                                      std::string_view text,
                                      const char* what,
                                      NamesOf names_of,
                                      std::string* why) {
  auto fail = [&](const std::string& message) -> std::optional<std::size_t> {
    if (why != nullptr) *why = message;
    return std::nullopt;
  };
  if (text.find(',') == std::string_view::npos) {
    // A bare integer is always a joint index (the trace contract); otherwise, with one agent, a
    // name.
    if (auto joint = parse_unsigned(text)) {
      if (*joint < space.size()) return joint;
      return fail(std::string("joint ") + what + " index " + excerpt(text) +
                  " out of range (there are " + std::to_string(space.size()) + ")");
    }
    if (space.num_agents() == 1) {
      for (std::size_t i = 0; i < names_of(0).size(); ++i)
        if (names_of(0)[i] == text) return i;
      return fail(std::string("unknown ") + what + " '" + excerpt(text) + "'");
    }
    return fail(std::string("expected a joint ") + what + " index or one " + what +
                " per agent joined by ',' (" + std::to_string(space.num_agents()) +
                " agents), found '" + excerpt(text) + "'");
  }
  std::vector<std::size_t> parts;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = text.find(',', pos);
    const std::string_view part =
        text.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    const std::size_t agent = parts.size();
    if (agent >= space.num_agents())
      return fail(std::string("'") + excerpt(text) + "' names more " + what +
                  "s than there are agents (" + std::to_string(space.num_agents()) + ")");
    const std::optional<std::size_t> index = find_name(names_of(agent), part);
    if (!index)
      return fail(std::string("unknown ") + what + " '" + excerpt(part) + "' for agent " +
                  std::to_string(agent));
    parts.push_back(*index);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (parts.size() != space.num_agents())
    return fail(std::string("'") + excerpt(text) + "' names " + std::to_string(parts.size()) + " " +
                what + "s, expected one per agent (" + std::to_string(space.num_agents()) + ")");
  return space.compose(parts);
}

}  // namespace

std::optional<std::size_t> Mpomdp::find_joint_action(std::string_view text,
                                                     std::string* why) const {
  return find_joint(
      joint_actions, text, "action",
      [this](std::size_t i) -> const std::vector<std::string>& { return agents[i].actions; }, why);
}

std::optional<std::size_t> Mpomdp::find_joint_observation(std::string_view text,
                                                          std::string* why) const {
  return find_joint(
      joint_observations, text, "observation",
      [this](std::size_t i) -> const std::vector<std::string>& { return agents[i].observations; },
      why);
}

std::optional<std::size_t> Mpomdp::find_state(std::string_view text) const {
  return find_name(states, text);
}

std::string Mpomdp::joint_action_name(std::size_t ja) const {
  return joint_name(joint_actions, ja, [this](std::size_t i) -> const std::vector<std::string>& {
    return agents[i].actions;
  });
}

std::string Mpomdp::joint_observation_name(std::size_t jz) const {
  return joint_name(
      joint_observations, jz,
      [this](std::size_t i) -> const std::vector<std::string>& { return agents[i].observations; });
}

}  // namespace beliefguard
