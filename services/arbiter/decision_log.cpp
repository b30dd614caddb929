// The decision log read back, line by line, with json_field (the log is flat JSON this project
// writes).
#include "decision_log.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "json_text.hpp"

namespace beliefguard::services {
namespace {

class LineReader {
 public:
  LineReader(const std::string& where, std::size_t line_no, const std::string& line)
      : place_(where + ":" + std::to_string(line_no)), line_(line) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(place_ + ": " + what + " in the decision log line " + line_);
  }
  std::optional<std::string> raw(const std::string& key) const { return json_field(line_, key); }
  std::string text(const std::string& key) const {
    const auto v = raw(key);
    if (!v) fail("no \"" + key + "\"");
    return *v;
  }
  std::uint64_t uint(const std::string& key) const {
    const std::string v = text(key);
    std::uint64_t x = 0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (ec != std::errc() || ptr != v.data() + v.size())
      fail("\"" + key + "\" is " + v + ", expected an unsigned integer");
    return x;
  }
  bool flag(const std::string& key) const {
    const std::string v = text(key);
    if (v != "true" && v != "false") fail("\"" + key + "\" is " + v + ", expected true or false");
    return v == "true";
  }
  std::optional<bool> nullable_flag(const std::string& key) const {
    const auto v = raw(key);
    if (!v || *v == "null") return std::nullopt;
    return flag(key);
  }
  /// A number, or `otherwise` when absent or null (non-finite values are logged as null).
  double number(const std::string& key, double otherwise) const {
    const auto v = raw(key);
    if (!v || *v == "null") return otherwise;
    char* end = nullptr;
    const double x = std::strtod(v->c_str(), &end);
    if (end != v->c_str() + v->size() || !std::isfinite(x))
      fail("\"" + key + "\" is " + *v + ", expected a number");
    return x;
  }

 private:
  std::string place_;
  const std::string& line_;
};

}  // namespace

std::size_t complete_prefix(const std::string& text) {
  const std::size_t last = text.rfind('\n');
  return last == std::string::npos ? 0 : last + 1;
}

DecisionLogState read_decision_log(std::istream& in,
                                   const std::string& where,
                                   std::size_t joint_actions) {
  DecisionLogState state;
  bool header = false;
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    const LineReader r(where, line_no, line);
    if (line.front() != '{' || line.back() != '}') r.fail("not a JSON object");
    if (state.ended) r.fail("a line after the mission's end");
    if (const auto event = r.raw("event")) {
      if (*event == "start") {
        if (header) r.fail("a second start line");
        header = true;
        state.scenario = r.text("scenario");
        state.mission = r.text("mission");
        state.seed = r.uint("seed");
        state.algorithm = r.text("algorithm");
        state.lookahead = r.text("lookahead");
      } else if (!header) {
        r.fail("the start line must come first");
      } else if (*event == "end") {
        state.ended = true;
      } else if (*event == "resume") {
        ++state.resumes;
      } else if (*event == "agent_lost") {
        ++state.agents_lost;
      } else if (*event == "agent_clash") {
        ++state.agent_clashes;
      }
      continue;
    }
    if (!header) r.fail("the start line must come first");
    LoggedDecision d;
    transport::CommandMsg& c = d.command;
    const std::uint64_t step = r.uint("step");
    if (step != state.decisions.size())
      r.fail("step " + std::to_string(step) + " where step " +
             std::to_string(state.decisions.size()) + " was expected");
    c.step = static_cast<std::uint32_t>(step);
    const std::uint64_t command = r.uint("command");
    if (command >= joint_actions)
      r.fail("joint action " + std::to_string(command) + " out of range");
    c.joint_action = static_cast<std::uint32_t>(command);
    if (const auto p = r.raw("proposed"); p && *p != "null") {
      const std::uint64_t proposed = r.uint("proposed");
      if (proposed >= joint_actions)
        r.fail("proposed joint action " + std::to_string(proposed) + " out of range");
      c.proposed = static_cast<std::int32_t>(proposed);
    }
    c.fallback = r.flag("fallback");
    c.filtered = r.flag("filtered");
    c.feasible = r.nullable_flag("feasible").value_or(false);
    c.h = r.number("h_min", 0.0);
    // As published: a fallback carries no report (0), a decision's missing margin is the lowest
    // double.
    c.margin = r.number("margin", c.fallback ? 0.0 : std::numeric_limits<double>::lowest());
    c.reason = r.text("reason");
    d.constraint_violation = r.nullable_flag("constraint_violation").value_or(false);
    if (const auto digest = r.raw("belief_digest"); digest && *digest != "null") {
      std::uint64_t x = 0;
      const auto [ptr, ec] =
          std::from_chars(digest->data(), digest->data() + digest->size(), x, 16);
      if (digest->size() != 16 || ec != std::errc() || ptr != digest->data() + digest->size())
        r.fail("\"belief_digest\" is " + *digest + ", expected 16 hex digits");
      d.belief_digest = x;
    }
    if (r.raw("belief_safety_violations"))
      state.belief_safety_violations = r.uint("belief_safety_violations");
    if (const auto j = r.raw("judged_through"); j && *j != "null") {
      const std::uint64_t through = r.uint("judged_through");
      if (through > 0xFFFFFFFFu) r.fail("\"judged_through\" out of range");
      state.judged_through = static_cast<std::uint32_t>(through);
    }
    if (step == 0 && !c.fallback) {
      const std::string h = r.text("h");
      if (h.size() < 2 || h.front() != '[' || h.back() != ']')
        r.fail("\"h\" is " + h + ", expected an array");
      std::istringstream items(h.substr(1, h.size() - 2));
      for (std::string item; std::getline(items, item, ',');) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v))
          r.fail("\"h\" holds " + item + ", expected numbers");
        state.h_at_start.push_back(v);
      }
    }
    state.decisions.push_back(std::move(d));
  }
  if (!header && line_no > 0) throw std::invalid_argument(where + ": no start line");
  return state;
}

}  // namespace beliefguard::services
