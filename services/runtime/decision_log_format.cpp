// The decision log's one writer (to_json, printed by json_line: doubles with 17 significant
// digits) and one reader (nlohmann parse, then typed fields that name the field when they fail).
#include "decision_log_format.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>

#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/transport/status_line.hpp"
#include "json_text.hpp"

namespace beliefguard::services {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

constexpr std::uint64_t kMaxU32 = std::numeric_limits<std::uint32_t>::max();

struct CauseName {
  FallbackCause cause;
  std::string_view text;
};
constexpr CauseName kCauses[] = {
    {FallbackCause::kLate, "late"},
    {FallbackCause::kLost, "lost"},
    {FallbackCause::kInconsistent, "inconsistent"},
    {FallbackCause::kBeliefMismatch, "belief_mismatch"},
    {FallbackCause::kAgentClash, "agent_clash"},
    {FallbackCause::kArbiterClash, "arbiter_clash"},
};

// ---- writing

template <class T>
ordered_json nullable(const std::optional<T>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json hex_or_null(const std::optional<std::uint64_t>& d) {
  return d ? ordered_json(transport::hex_digest(*d)) : ordered_json(nullptr);
}

ordered_json to_json(const LogStart& s) {
  return {{"event", "start"},
          {"scenario", s.scenario},
          {"mission", s.mission},
          {"model", s.model},
          {"seed", s.seed},
          {"algorithm", s.algorithm},
          {"lookahead", s.lookahead},
          {"fallback", nullable(s.fallback)},
          {"step_timeout_ms", nullable(s.step_timeout_ms)},
          {"robots", s.robots}};
}

ordered_json to_json(const LogDecision& d) {
  ordered_json j = {{"step", d.step},
                    {"proposed", nullable(d.proposed)},
                    {"source", nullable(d.source)},
                    {"command", d.command},
                    {"moves", d.moves},
                    {"fallback", d.fallback},
                    {"filtered", d.filtered},
                    {"feasible", nullable(d.feasible)}};
  if (!d.fallback) {
    j["proposal_admissible"] = nullable(d.proposal_admissible);
    j["constraint_violation"] = nullable(d.constraint_violation);
    j["h"] = d.h;
    j["h_min"] = nullable(d.h_min);
    j["margin"] = nullable(d.margin);
  }
  j["reason"] = d.reason;
  if (d.cause) j["cause"] = to_string(*d.cause);
  if (!d.fallback) j["belief_replica"] = nullable(d.belief_replica);
  j["belief_digest"] = hex_or_null(d.belief_digest);
  ordered_json digests = ordered_json::object();
  for (const auto& [replica, digest] : d.digests)
    digests[std::to_string(replica)] = transport::hex_digest(digest);
  j["digests"] = std::move(digests);
  if (d.belief_safety_violations) {
    j["belief_safety_violations"] = *d.belief_safety_violations;
    j["judged_through"] = nullable(d.judged_through);
  }
  return j;
}

ordered_json to_json(const LogResume& r) {
  return {{"event", "resume"},
          {"next_step", r.next_step},
          {"decisions", r.decisions},
          {"resumes", r.resumes}};
}

ordered_json to_json(const LogAgentLost& e) {
  return {{"event", "agent_lost"},
          {"agent", e.agent},
          {"step", e.step},
          {"silent_ms", e.silent_ms},
          {"stalled_ms", e.stalled_ms},
          {"alive_writers", e.alive_writers},
          {"alive_writers_peak", e.alive_writers_peak}};
}

ordered_json to_json(const LogAgentBack& e) {
  return {{"event", "agent_back"},
          {"agent", e.agent},
          {"step", e.step},
          {"evidence", e.evidence},
          {"incarnation", e.incarnation}};
}

ordered_json to_json(const LogAgentClash& e) {
  return {{"event", "agent_clash"},
          {"agent", e.agent},
          {"step", e.step},
          {"incarnations", e.incarnations}};
}

ordered_json to_json(const LogArbiterClash& e) {
  return {{"event", "arbiter_clash"},
          {"step", e.step},
          {"incarnations", e.incarnations},
          {"self", e.self}};
}

ordered_json to_json(const LogEnd& e) {
  return {{"event", "end"},
          {"outcome", e.outcome},
          {"steps", e.steps},
          {"decisions", e.decisions},
          {"interventions", e.interventions},
          {"constraint_violations", e.constraint_violations},
          {"belief_safety_violations", e.belief_safety_violations},
          {"fallbacks", e.fallbacks},
          {"dropped_proposals", e.dropped_proposals},
          {"agents_lost", e.agents_lost},
          {"agent_clashes", e.agent_clashes}};
}

// ---- reading

// A JSON value as an error shows it: its text, cut to a few dozen characters.
std::string shown(const json& v) {
  return excerpt(v.dump(-1, ' ', false, json::error_handler_t::replace), 60);
}

// The fields of one parsed line, each read with its type or a DecisionLogError that names it.
class Fields {
 public:
  Fields(const json& j, const std::string& place, std::string kind)
      : j_(j), place_(place), kind_(std::move(kind)) {}

  [[noreturn]] void fail(const std::string& detail) const {
    throw DecisionLogError(place_, detail + " in " + kind_);
  }
  [[noreturn]] void wrong(const std::string& key,
                          const json& v,
                          const std::string& expected) const {
    fail("\"" + key + "\" is " + shown(v) + ", expected " + expected);
  }
  // nullptr when absent or null.
  const json* get(const std::string& key) const {
    const auto it = j_.find(key);
    return it == j_.end() || it->is_null() ? nullptr : &*it;
  }
  const json& required(const std::string& key) const {
    const json* v = get(key);
    if (!v) fail("no \"" + key + "\"");
    return *v;
  }

  std::string text(const std::string& key) const { return as_text(key, required(key)); }
  std::string text_or(const std::string& key, const std::string& otherwise) const {
    const json* v = get(key);
    return v ? as_text(key, *v) : otherwise;
  }
  std::optional<std::string> nullable_text(const std::string& key) const {
    const json* v = get(key);
    return v ? std::optional(as_text(key, *v)) : std::nullopt;
  }
  std::uint64_t uint(const std::string& key, std::uint64_t max = UINT64_MAX) const {
    return as_uint(key, required(key), max);
  }
  std::optional<std::uint64_t> nullable_uint(const std::string& key,
                                             std::uint64_t max = UINT64_MAX) const {
    const json* v = get(key);
    return v ? std::optional(as_uint(key, *v, max)) : std::nullopt;
  }
  std::uint64_t uint_or_zero(const std::string& key) const {
    return nullable_uint(key).value_or(0);
  }
  std::int64_t int_or_zero(const std::string& key,
                           std::int64_t min = INT64_MIN,
                           std::int64_t max = INT64_MAX) const {
    const json* v = get(key);
    if (!v) return 0;
    if (!v->is_number_integer()) wrong(key, *v, "an integer");
    if (v->is_number_unsigned() && v->get<std::uint64_t>() > static_cast<std::uint64_t>(max))
      wrong(key, *v, "an integer up to " + std::to_string(max));
    const std::int64_t x = v->is_number_unsigned()
                               ? static_cast<std::int64_t>(v->get<std::uint64_t>())
                               : v->get<std::int64_t>();
    if (x < min || x > max)
      wrong(key, *v, "an integer in " + std::to_string(min) + ".." + std::to_string(max));
    return x;
  }
  std::optional<bool> nullable_flag(const std::string& key) const {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_boolean()) wrong(key, *v, "true or false");
    return v->get<bool>();
  }
  bool flag_or(const std::string& key, bool otherwise) const {
    return nullable_flag(key).value_or(otherwise);
  }
  std::optional<double> nullable_number(const std::string& key) const {
    const json* v = get(key);
    if (!v) return std::nullopt;
    if (!v->is_number()) wrong(key, *v, "a number");
    return v->get<double>();
  }
  std::vector<std::string> texts(const std::string& key) const {
    std::vector<std::string> out;
    const json* v = get(key);
    if (!v) return out;
    if (!v->is_array()) wrong(key, *v, "an array of strings");
    for (const json& item : *v) {
      if (!item.is_string()) wrong(key, *v, "an array of strings");
      out.push_back(item.get<std::string>());
    }
    return out;
  }
  std::vector<double> numbers(const std::string& key) const {
    std::vector<double> out;
    const json* v = get(key);
    if (!v) return out;
    if (!v->is_array()) wrong(key, *v, "an array of numbers");
    for (const json& item : *v) {
      if (item.is_null()) {
        out.push_back(std::numeric_limits<double>::quiet_NaN());  // written for a non-finite h
      } else if (item.is_number()) {
        out.push_back(item.get<double>());
      } else {
        wrong(key, *v, "an array of numbers");
      }
    }
    return out;
  }
  std::optional<std::uint64_t> nullable_hex(const std::string& key) const {
    const json* v = get(key);
    return v ? std::optional(as_hex(key, *v)) : std::nullopt;
  }
  std::map<std::uint32_t, std::uint64_t> digests(const std::string& key) const {
    std::map<std::uint32_t, std::uint64_t> out;
    const json* v = get(key);
    if (!v) return out;
    if (!v->is_object()) wrong(key, *v, "an object of replica → digest");
    for (const auto& [replica, digest] : v->items()) {
      std::uint32_t r = 0;
      const auto [ptr, ec] = std::from_chars(replica.data(), replica.data() + replica.size(), r);
      if (replica.empty() || ec != std::errc() || ptr != replica.data() + replica.size())
        fail("\"" + key + "\" has the key \"" + excerpt(replica) + "\", expected a replica number");
      out[r] = as_hex(key + "." + excerpt(replica), digest);
    }
    return out;
  }

 private:
  std::string as_text(const std::string& key, const json& v) const {
    if (!v.is_string()) wrong(key, v, "a string");
    return v.get<std::string>();
  }
  std::uint64_t as_uint(const std::string& key, const json& v, std::uint64_t max) const {
    if (!v.is_number_unsigned()) wrong(key, v, "an unsigned integer");
    const std::uint64_t x = v.get<std::uint64_t>();
    if (x > max) wrong(key, v, "an unsigned integer up to " + std::to_string(max));
    return x;
  }
  std::uint64_t as_hex(const std::string& key, const json& v) const {
    const std::string s = v.is_string() ? v.get<std::string>() : std::string();
    std::uint64_t x = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x, 16);
    if (s.size() != 16 || ec != std::errc() || ptr != s.data() + s.size())
      wrong(key, v, "16 hex digits");
    return x;
  }

  const json& j_;
  const std::string& place_;
  std::string kind_;
};

LogStart parse_start(const Fields& f) {
  LogStart s;
  s.scenario = f.text("scenario");
  s.mission = f.text("mission");
  s.model = f.text_or("model", "");
  s.seed = f.uint("seed");
  s.algorithm = f.text("algorithm");
  s.lookahead = f.text("lookahead");
  if (const auto fb = f.nullable_uint("fallback", kMaxU32))
    s.fallback = static_cast<std::uint32_t>(*fb);
  s.step_timeout_ms = f.nullable_uint("step_timeout_ms");
  s.robots = f.texts("robots");
  return s;
}

LogDecision parse_decision(const Fields& f) {
  LogDecision d;
  d.step = static_cast<std::uint32_t>(f.uint("step", kMaxU32));
  if (const auto p = f.nullable_uint("proposed", kMaxU32))
    d.proposed = static_cast<std::uint32_t>(*p);
  d.source = f.nullable_text("source");
  d.command = static_cast<std::uint32_t>(f.uint("command", kMaxU32));
  d.moves = f.texts("moves");
  d.fallback = f.flag_or("fallback", false);
  d.filtered = f.flag_or("filtered", false);
  d.feasible = f.nullable_flag("feasible");
  d.reason = f.text_or("reason", "");
  if (const auto cause = f.nullable_text("cause")) {
    d.cause = fallback_cause_from_string(*cause);
    if (!d.cause) {
      std::string known;
      for (const CauseName& c : kCauses) known += (known.empty() ? "" : ", ") + std::string(c.text);
      f.fail("\"cause\" is \"" + *cause + "\", expected one of " + known);
    }
  }
  d.proposal_admissible = f.nullable_flag("proposal_admissible");
  d.constraint_violation = f.nullable_flag("constraint_violation");
  d.h = f.numbers("h");
  d.h_min = f.nullable_number("h_min");
  d.margin = f.nullable_number("margin");
  if (const auto r = f.nullable_uint("belief_replica", kMaxU32))
    d.belief_replica = static_cast<std::uint32_t>(*r);
  d.belief_digest = f.nullable_hex("belief_digest");
  d.digests = f.digests("digests");
  d.belief_safety_violations = f.nullable_uint("belief_safety_violations");
  if (const auto t = f.nullable_uint("judged_through", kMaxU32))
    d.judged_through = static_cast<std::uint32_t>(*t);
  return d;
}

std::uint32_t step_of(const Fields& f) {
  return static_cast<std::uint32_t>(f.uint("step", kMaxU32));
}

}  // namespace

std::string_view to_string(FallbackCause cause) {
  for (const CauseName& c : kCauses)
    if (c.cause == cause) return c.text;
  return "?";
}

std::optional<FallbackCause> fallback_cause_from_string(std::string_view text) {
  for (const CauseName& c : kCauses)
    if (c.text == text) return c.cause;
  return std::nullopt;
}

DecisionLogError::DecisionLogError(std::string place, std::string detail)
    : std::invalid_argument(place + ": error: " + detail),
      place_(std::move(place)),
      detail_(std::move(detail)) {}

std::string to_json_line(const DecisionLogRecord& record) {
  return json_line(std::visit([](const auto& r) { return to_json(r); }, record));
}

DecisionLogRecord parse_decision_log_line(const std::string& text, const std::string& place) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw DecisionLogError(place, "not a JSON line (" + excerpt(e.what(), 160) + ")");
  }
  if (!j.is_object()) throw DecisionLogError(place, "not a JSON object");
  const auto event = j.find("event");
  if (event == j.end()) return parse_decision(Fields(j, place, "a decision line"));
  if (!event->is_string())
    throw DecisionLogError(place, "\"event\" is " + shown(*event) + ", expected a string");
  const std::string kind = event->get<std::string>();
  const Fields f(j, place, "the " + kind + " line");
  if (kind == "start") return parse_start(f);
  if (kind == "resume")
    return LogResume{static_cast<std::uint32_t>(f.uint("next_step", kMaxU32)), f.uint("decisions"),
                     f.uint("resumes")};
  if (kind == "agent_lost") {
    LogAgentLost e;
    e.agent = f.text("agent");
    e.step = step_of(f);
    e.silent_ms = f.int_or_zero("silent_ms");
    e.stalled_ms = f.int_or_zero("stalled_ms");
    e.alive_writers =
        static_cast<std::int32_t>(f.int_or_zero("alive_writers", INT32_MIN, INT32_MAX));
    e.alive_writers_peak =
        static_cast<std::int32_t>(f.int_or_zero("alive_writers_peak", INT32_MIN, INT32_MAX));
    return e;
  }
  if (kind == "agent_back")
    return LogAgentBack{f.text("agent"), step_of(f), f.text_or("evidence", ""),
                        f.text_or("incarnation", "")};
  if (kind == "agent_clash")
    return LogAgentClash{f.text("agent"), step_of(f), f.texts("incarnations")};
  if (kind == "arbiter_clash")
    return LogArbiterClash{step_of(f), f.texts("incarnations"), f.text_or("self", "")};
  if (kind == "end") {
    LogEnd e;
    e.outcome = f.text("outcome");
    e.steps = f.uint_or_zero("steps");
    e.decisions = f.uint_or_zero("decisions");
    e.interventions = f.uint_or_zero("interventions");
    e.constraint_violations = f.uint_or_zero("constraint_violations");
    e.belief_safety_violations = f.uint_or_zero("belief_safety_violations");
    e.fallbacks = f.uint_or_zero("fallbacks");
    e.dropped_proposals = f.uint_or_zero("dropped_proposals");
    e.agents_lost = f.uint_or_zero("agents_lost");
    e.agent_clashes = f.uint_or_zero("agent_clashes");
    return e;
  }
  throw DecisionLogError(place, "\"event\" is \"" + excerpt(kind) +
                                    "\", expected start, resume, agent_lost, agent_back, "
                                    "agent_clash, arbiter_clash or end");
}

namespace {

// One line of at most kMaxLogLineBytes into `line`; false at the end. The stream is checked: a log
// that cannot be read, or /dev/zero, is an error at its line rather than a silent end or a hang.
bool read_log_line(std::istream& in, std::string& line, const std::string& where, std::size_t n) {
  line.clear();
  bool any = false;
  char c = 0;
  while (in.get(c)) {
    any = true;
    if (c == '\n') break;
    if (c == '\0')
      throw DecisionLogError(where + ":" + std::to_string(n), "NUL byte: a decision log is text");
    if (line.size() == kMaxLogLineBytes)
      throw DecisionLogError(where + ":" + std::to_string(n),
                             "line longer than " + std::to_string(kMaxLogLineBytes) + " bytes");
    line.push_back(c);
  }
  if (in.bad()) throw DecisionLogError(where + ":" + std::to_string(n), "cannot read the log");
  return any;
}

}  // namespace

bool DecisionLogWriter::write(const DecisionLogRecord& record) {
  if (!out_) return true;
  *out_ << to_json_line(record) << '\n';
  out_->flush();
  return static_cast<bool>(*out_);
}

void for_each_decision_log_line(std::istream& in,
                                const std::string& where,
                                const std::function<void(const DecisionLogEntry&)>& take) {
  std::size_t n = 0;
  for (std::string line; read_log_line(in, line, where, n + 1);) {
    ++n;
    if (line.empty()) continue;
    take({n, parse_decision_log_line(line, where + ":" + std::to_string(n))});
  }
}

std::vector<DecisionLogEntry> read_decision_log(std::istream& in, const std::string& where) {
  std::vector<DecisionLogEntry> out;
  for_each_decision_log_line(in, where, [&](const DecisionLogEntry& e) { out.push_back(e); });
  return out;
}

std::vector<DecisionLogEntry> read_decision_log(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw DecisionLogError(path.string(), "cannot open the decision log");
  return read_decision_log(in, path.string());
}

}  // namespace beliefguard::services
