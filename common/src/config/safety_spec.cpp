// Safety spec files: a strict reader over yaml-cpp that resolves names against the model and
// points every error at FILE:LINE:COL of the offending key or value (yaml-cpp marks are 0-based).
#include "beliefguard/config/safety_spec.hpp"

#include <fnmatch.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>
#include <unordered_map>

#include "beliefguard/model/diagnostic.hpp"
#include "yaml_reader.hpp"

namespace beliefguard {
namespace {

// Deeper trees than this are certainly a mistake (or hostile input); refuse before the stack
// suffers.
constexpr int kMaxDepth = 64;

using config::YamlEntry;
using Entry = YamlEntry;

class SpecReader : public config::YamlReader {
 public:
  SpecReader(const std::string& file, const Mpomdp& model) : YamlReader(file), model_(model) {}

  SafetySpec read(const YAML::Node& root) {
    if (!root.IsMap())
      fail(root,
           "expected a mapping of safety spec keys (alpha, lookahead, algorithm, barrier, "
           "barriers, fallback)");
    SafetySpec spec;
    bool has_alpha = false;
    for (const Entry& e : entries(root, "safety spec")) {
      if (e.key == "alpha") {
        const double alpha = number(e.value, "alpha");
        if (!(alpha > 0.0 && alpha < 1.0))
          fail(e.value, "alpha: must be in (0, 1) (α(r) = alpha·r), found " + shown(e.value));
        spec.alpha0 = alpha;
        has_alpha = true;
      } else if (e.key == "lookahead") {
        const std::optional<Lookahead> l = lookahead_from_string(scalar(e.value, "lookahead"));
        if (!l)
          fail(e.value, "lookahead: expected predicted, worst_case or paper, found " +
                            quote(e.value.Scalar()));
        spec.lookahead = *l;
      } else if (e.key == "algorithm") {
        const std::optional<Algorithm> a = algorithm_from_string(scalar(e.value, "algorithm"));
        if (!a)
          fail(e.value,
               "algorithm: expected greedy, per-agent or filter, found " + quote(e.value.Scalar()));
        spec.algorithm = *a;
      } else if (e.key == "barrier") {
        spec.barrier = expression(e.value, "barrier", 0);
      } else if (e.key == "barriers") {
        spec.agent_barriers = agent_barriers(e.value);
      } else if (e.key == "fallback") {
        const std::string text = scalar(e.value, "fallback");
        std::string why;
        const std::optional<std::size_t> ja = model_.find_joint_action(text, &why);
        if (!ja) fail(e.value, "fallback: " + why);
        spec.fallback = *ja;
      } else {
        fail(e.key_node,
             "unknown key " + quote(e.key) +
                 " (expected alpha, lookahead, algorithm, barrier, barriers or fallback)");
      }
    }
    if (!has_alpha) fail(root, "missing required key 'alpha' (α(r) = alpha·r, 0 < alpha < 1)");
    return spec;
  }

 private:
  Barrier expression(const YAML::Node& node, const std::string& key, int depth) const {
    if (depth > kMaxDepth)
      fail(node, key + ": barrier nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (!node.IsMap())
      fail(node, key +
                     ": expected a barrier expression (a mapping with one of at_least, at_most, "
                     "all, any, not)");
    const std::vector<Entry> ops = entries(node, key);
    if (ops.empty())
      fail(node,
           key + ": empty barrier expression (expected one of at_least, at_most, all, any, not)");
    if (ops.size() > 1)
      fail(ops[1].key_node, key + ": barrier node has two operators (" + quote(ops[0].key) +
                                " and " + quote(ops[1].key) + "); combine them under all: or any:");
    const Entry& op = ops.front();
    if (op.key == "at_least" || op.key == "at_most") return atom(op);
    if (op.key == "not") return Barrier::negate(expression(op.value, "not", depth + 1));
    if (op.key == "all" || op.key == "any") {
      if (!op.value.IsSequence())
        fail(op.value, op.key + ": expected a list of barrier expressions");
      if (op.value.size() == 0) fail(op.value, op.key + ": needs at least one barrier expression");
      std::vector<Barrier> parts;
      for (const YAML::Node& part : items(op.value))
        parts.push_back(expression(part, op.key, depth + 1));
      return op.key == "all" ? Barrier::all(std::move(parts)) : Barrier::any(std::move(parts));
    }
    fail(op.key_node, key + ": unknown barrier operator " + quote(op.key) +
                          " (expected at_least, at_most, all, any or not)");
  }

  Barrier atom(const Entry& op) const {
    std::optional<std::vector<std::size_t>> states;
    std::optional<double> p;
    for (const Entry& e : entries(op.value, op.key)) {
      if (e.key == "states") {
        states = state_list(e.value);
      } else if (e.key == "p") {
        const double value = number(e.value, "p");
        if (!(value >= 0.0 && value <= 1.0))
          fail(e.value, "p: must be in [0, 1], found " + shown(e.value));
        p = value;
      } else {
        fail(e.key_node, op.key + ": unknown key " + quote(e.key) + " (expected states and p)");
      }
    }
    if (!states) fail(op.key_node, op.key + ": missing 'states'");
    if (!p) fail(op.key_node, op.key + ": missing 'p'");
    return op.key == "at_least" ? Barrier::at_least(std::move(*states), *p)
                                : Barrier::at_most(std::move(*states), *p);
  }

  // Each item names states by name, index, range of indices (`0..63`) or glob on names (`u0*_g*`,
  // fnmatch: `*`, `?`, `[...]`); a name is looked up first, so a state called `a*` is itself. One
  // item may stand alone instead of the list.
  std::vector<std::size_t> state_list(const YAML::Node& node) const {
    if (node.IsScalar()) return states_named(node);
    if (!node.IsSequence())
      fail(node, "states: expected a list of state names, indices, ranges (0..63) or patterns");
    if (node.size() == 0) fail(node, "states: needs at least one state");
    std::vector<std::size_t> out;
    for (const YAML::Node& item : items(node)) {
      const std::vector<std::size_t> named = states_named(item);
      out.insert(out.end(), named.begin(), named.end());
    }
    return out;
  }

  std::vector<std::size_t> states_named(const YAML::Node& item) const {
    const std::string text = scalar(item, "states");
    if (const std::optional<std::size_t> q = find_state(text)) return {*q};
    const std::size_t n = model_.num_states();
    if (is_index(text))
      fail(item, "states: state index " + excerpt(text) + " out of range (the model has " +
                     std::to_string(n) + " states: 0.." + std::to_string(n - 1) + ")");
    if (const std::size_t dots = text.find(".."); dots != std::string::npos) {
      const std::string first = text.substr(0, dots), last = text.substr(dots + 2);
      if (!is_index(first) || !is_index(last))
        fail(item, "states: range " + quote(text) + " is not FIRST..LAST of state indices");
      const std::optional<std::size_t> a = index_below(first, n), b = index_below(last, n);
      if (!a || !b)
        fail(item, "states: range " + quote(text) + " goes past the last state (the model has " +
                       std::to_string(n) + " states: 0.." + std::to_string(n - 1) + ")");
      if (*a > *b) fail(item, "states: range " + quote(text) + " is empty (FIRST > LAST)");
      std::vector<std::size_t> out;
      for (std::size_t q = *a; q <= *b; ++q) out.push_back(q);
      return out;
    }
    if (text.find_first_of("*?[") != std::string::npos) {
      std::vector<std::size_t> out;
      for (std::size_t q = 0; q < n; ++q)
        if (::fnmatch(text.c_str(), model_.states[q].c_str(), 0) == 0) out.push_back(q);
      if (out.empty()) fail(item, "states: pattern " + quote(text) + " matches no state name");
      return out;
    }
    fail(item, "states: unknown state " + quote(text));
  }

  static bool is_index(const std::string& text) {
    return !text.empty() &&
           std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  }

  static std::optional<std::size_t> index_below(const std::string& digits, std::size_t n) {
    std::size_t q = 0;
    const char* end = digits.data() + digits.size();
    const auto [ptr, ec] = std::from_chars(digits.data(), end, q);
    if (ec != std::errc() || ptr != end || q >= n) return std::nullopt;
    return q;
  }

  std::vector<NamedBarrier> agent_barriers(const YAML::Node& node) const {
    const std::vector<Entry> items = entries(node, "barriers");
    if (items.empty())
      fail(node, "barriers: names no agent (expected one barrier expression per agent)");
    std::vector<std::pair<std::size_t, NamedBarrier>> found;
    for (const Entry& e : items) {
      const std::optional<std::size_t> agent = find_agent(e.key);
      if (!agent)
        fail(e.key_node, "barriers: unknown agent " + quote(e.key) + " (" + agent_list() + ")");
      for (const auto& [seen, named] : found)
        if (seen == *agent)
          fail(e.key_node, "barriers: agent " + quote(e.key) + " has two barriers");
      const std::string& name = model_.agents[*agent].name;
      found.emplace_back(*agent,
                         NamedBarrier{name.empty() ? std::to_string(*agent) : name,
                                      expression(e.value, "barriers: " + excerpt(e.key), 0)});
    }
    std::sort(found.begin(), found.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    std::vector<NamedBarrier> out;
    out.reserve(found.size());
    for (auto& [agent, named] : found) out.push_back(std::move(named));
    return out;
  }

  std::optional<std::size_t> find_agent(const std::string& text) const {
    for (std::size_t i = 0; i < model_.num_agents(); ++i)
      if (model_.agents[i].name == text) return i;
    if (text.empty() ||
        !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return std::nullopt;
    if (text.size() > 6) return std::nullopt;  // no model has a million agents; avoids overflow
    const std::size_t index = std::stoul(text);
    return index < model_.num_agents() ? std::optional<std::size_t>(index) : std::nullopt;
  }

  std::string agent_list() const {
    std::string out = "the model has " + std::to_string(model_.num_agents()) + " agent" +
                      (model_.num_agents() == 1 ? "" : "s");
    for (std::size_t i = 0; i < model_.num_agents(); ++i) {
      out += i == 0 ? ": " : ", ";
      out += model_.agents[i].name.empty() ? std::to_string(i) : model_.agents[i].name;
    }
    return out;
  }

  // Mpomdp::find_state, through a hash index of the names built at the first use: a linear scan
  // per listed state made a long list against a large model quadratic (190 000 states listed of
  // 300 000: 58 s).
  std::optional<std::size_t> find_state(const std::string& text) const {
    if (state_index_.empty()) {
      state_index_.reserve(model_.states.size());
      for (std::size_t q = 0; q < model_.states.size(); ++q)
        state_index_.emplace(model_.states[q], q);  // the first of equal names, as find_state
    }
    if (const auto it = state_index_.find(text); it != state_index_.end()) return it->second;
    // No name matched: a state index.
    if (!is_index(text)) return std::nullopt;
    return index_below(text, model_.num_states());
  }

  const Mpomdp& model_;
  mutable std::unordered_map<std::string_view, std::size_t> state_index_;
};

}  // namespace

SafetySpec parse_safety_spec(const std::string& text,
                             const std::string& file,
                             const Mpomdp& model) {
  const YAML::Node root = config::load_one_document(text, file, "safety spec");
  return SpecReader(file, model).read(root);
}

SafetySpec load_safety_spec(const std::string& path, const Mpomdp& model) {
  return parse_safety_spec(config::read_yaml_file(path, "safety spec"), path, model);
}

std::vector<NamedBarrier> constraints_for(const SafetySpec& spec,
                                          Algorithm algorithm,
                                          const std::string& file) {
  if (algorithm == Algorithm::kPerAgent) {
    if (spec.agent_barriers.empty())
      throw_input_error(
          file, {},
          "algorithm 'per-agent' needs a 'barriers:' mapping (one barrier expression per agent)");
    return spec.agent_barriers;
  }
  if (!spec.barrier)
    throw_input_error(file, {},
                      std::string("algorithm '") + to_string(algorithm) +
                          "' needs a 'barrier:' expression (the team barrier)");
  return {NamedBarrier{"", *spec.barrier}};
}

}  // namespace beliefguard
