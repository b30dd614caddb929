// Parser for MADP's `.dpomdp` format (docs/design.md §6): a fixed, newline-sensitive preamble, then
// Cassandra-style T/O/R entries over joint actions and joint observations, fed to ModelBuilder.
#include <algorithm>
#include <climits>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "beliefguard/io/model_loader.hpp"
#include "beliefguard/model/model_builder.hpp"
#include "number.hpp"

namespace beliefguard {
namespace {

// Bounds on declared sizes, checked before anything is allocated: a hostile `states: 99999999999`
// must be an error, not an allocation. The real MADP library stays far below these (largest:
// fireFighting_2_4_3 with 2025 states × 16 joint actions).
constexpr std::size_t kMaxAgents = 64;
constexpr std::size_t kMaxStates = 1'000'000;
constexpr std::size_t kMaxChoices = 100'000;  // actions or observations of one agent
constexpr std::size_t kMaxJoint = 1'000'000;  // joint actions or joint observations
// The builder keeps per-(state, joint action) bookkeeping and a dense |Q|×|A| reward: bound that
// product (and |Z|·|A| for the observation matrices) so memory stays in the low hundreds of MB at
// worst.
constexpr std::size_t kMaxPairs = 4'000'000;

constexpr std::size_t kAny = ModelBuilder::kAny;

constexpr const char* kPreambleOrder =
    "(the preamble is agents, discount, values, states, start, actions, observations, in this "
    "order)";

struct Token {
  std::string_view text;
  int column = 0;
};

struct Line {
  int number = 0;
  int end_column = 1;  // just past the last character, for "found end of line"
  std::vector<Token> tokens;
};

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// MADP identifiers: a letter, then letters, digits, '-' and '_'.
bool is_identifier(std::string_view s) {
  if (s.empty() || !is_alpha(s.front())) return false;
  return std::all_of(s.begin() + 1, s.end(),
                     [](char c) { return is_alpha(c) || is_digit(c) || c == '-' || c == '_'; });
}

int clamp_int(std::size_t v) {
  return v > static_cast<std::size_t>(INT_MAX) ? INT_MAX : static_cast<int>(v);
}

// A token as it appears in a message: quoted, cut, bytes that are not UTF-8 escaped.
std::string describe(std::string_view token) { return quote(token); }

// Splits the text into lines of tokens on demand. `:` is always a token of its own and `#` starts
// a comment, so `R: 0 1: 1` and trailing comments need no special cases. Lines without tokens
// (blank or comment-only) are skipped: MADP's own example files contain them.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  /// The next line with at least one token (kept until consume()), or nullptr at end of input.
  const Line* peek() {
    while (!has_line_ && pos_ < text_.size()) {
      std::size_t end = text_.find('\n', pos_);
      if (end == std::string_view::npos) end = text_.size();
      const std::string_view raw = text_.substr(pos_, end - pos_);
      pos_ = end + 1;
      if (line_number_ < INT_MAX) ++line_number_;
      tokenize(raw);
      has_line_ = !line_.tokens.empty();
    }
    return has_line_ ? &line_ : nullptr;
  }
  void consume() { has_line_ = false; }

  /// Where "end of input" is reported: just past the last character.
  SourceLocation end_location() const {
    const std::size_t last_newline = text_.rfind('\n');
    // Once every line has been read the count is known (a final '\n' opens one more, empty,
    // line); counting a 6 MB text again took 5% of its load.
    const bool read_all = pos_ >= text_.size() && !text_.empty();
    std::size_t lines =
        read_all ? static_cast<std::size_t>(line_number_) + (text_.back() == '\n' ? 1 : 0)
                 : 1 + static_cast<std::size_t>(std::count(text_.begin(), text_.end(), '\n'));
    const std::size_t column =
        last_newline == std::string_view::npos ? text_.size() + 1 : text_.size() - last_newline;
    return {clamp_int(lines), clamp_int(column)};
  }

 private:
  void tokenize(std::string_view raw) {
    line_.tokens.clear();
    line_.number = line_number_;
    std::size_t last_end = 0;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const char c = raw[i];
      if (c == '#') break;
      if (is_blank(c)) continue;
      std::size_t j = i + 1;
      if (c != ':')
        while (j < raw.size() && !is_blank(raw[j]) && raw[j] != ':' && raw[j] != '#') ++j;
      line_.tokens.push_back(Token{raw.substr(i, j - i), clamp_int(i + 1)});
      last_end = j;
      i = j - 1;
    }
    line_.end_column = clamp_int(last_end + 1);
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  int line_number_ = 0;
  bool has_line_ = false;
  Line line_;
};

// Names of the states or of one agent's actions/observations. Keys view the input text, which
// outlives the parse, so lookups allocate nothing.
struct NameTable {
  std::vector<std::string> names;
  std::unordered_map<std::string_view, std::size_t> index;  // empty when the file gave a count
};

// A joint action or observation as written: one joint index (or `*`), or one part per agent
// where each part may be `*`.
struct JointPattern {
  bool per_agent = false;
  std::size_t joint = kAny;
  std::vector<std::size_t> parts;
  std::vector<std::size_t> scratch;  // odometer for expanding per-agent wildcards

  // How many joint indices the pattern stands for, counting a full wildcard as one builder call.
  std::size_t calls(const JointSpace& space) const {
    if (!per_agent) return 1;
    std::size_t n = 1;
    bool all_any = true;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (parts[i] == kAny)
        n *= space.radix(i);
      else
        all_any = false;
    }
    return all_any ? 1 : n;
  }

  // Calls fn(joint index or kAny) once per joint index matched; a pattern of only `*` is kAny.
  template <typename Fn>
  void for_each(const JointSpace& space, Fn&& fn) {
    if (!per_agent) {
      fn(joint);
      return;
    }
    const bool any = std::find(parts.begin(), parts.end(), kAny) != parts.end();
    const bool all_any =
        std::all_of(parts.begin(), parts.end(), [](std::size_t p) { return p == kAny; });
    if (all_any) {
      fn(kAny);
      return;
    }
    if (!any) {
      fn(space.compose(parts));
      return;
    }
    scratch.assign(parts.size(), 0);
    for (std::size_t i = 0; i < parts.size(); ++i)
      if (parts[i] != kAny) scratch[i] = parts[i];
    while (true) {
      fn(space.compose(scratch));
      // Advance the last wildcard position first: joint indices then come out in increasing order.
      std::size_t i = parts.size();
      while (i-- > 0) {
        if (parts[i] != kAny) continue;
        if (++scratch[i] < space.radix(i)) break;
        scratch[i] = 0;
      }
      if (i == static_cast<std::size_t>(-1)) return;
    }
  }
};

struct Segment {
  std::size_t begin = 0;  // index into Line::tokens
  std::size_t count = 0;
};

class DpomdpParser {
 public:
  DpomdpParser(std::string_view text, std::string file, const ModelLimits& limits)
      : file_(std::move(file)), limits_(limits), reader_(text) {}

  LoadedModel parse() {
    parse_agents();
    parse_discount();
    parse_values();
    parse_states();
    parse_start_line();
    parse_agent_lines(true);
    parse_agent_lines(false);
    make_builder();
    if (start_.size() > 0) builder_->set_start(std::move(start_), start_where_);
    builder_->set_discount(discount_);
    builder_->set_values(values_);
    while (const Line* line = reader_.peek()) parse_entry(*line);
    builder_->set_end_location(reader_.end_location());
    LoadedModel out{std::move(*builder_).build(), std::move(warnings_)};
    return out;
  }

 private:
  [[noreturn]] void fail(SourceLocation where, const std::string& message) const {
    throw_input_error(file_, where, message);
  }
  [[noreturn]] void fail_at(const Line& line,
                            const Token& token,
                            const std::string& message) const {
    fail({line.number, token.column}, message);
  }
  [[noreturn]] void fail_end_of_line(const Line& line, const std::string& expected) const {
    fail({line.number, line.end_column}, expected + ", found end of line");
  }
  void warn(SourceLocation where, std::string message) {
    warnings_.push_back(Diagnostic{Severity::kWarning, file_, where, std::move(message)});
  }

  // ---- preamble -------------------------------------------------------------------------------

  // Checks that the next line is `keyword:` (or `start include:`-like forms are handled by the
  // caller) and returns it; the line stays current until the caller consumes it.
  const Line& expect_header(std::string_view keyword) {
    const Line* line = reader_.peek();
    const std::string expected = "expected '" + std::string(keyword) + ":' " + kPreambleOrder;
    if (line == nullptr) fail(reader_.end_location(), expected + ", found end of input");
    const Token& first = line->tokens[0];
    if (first.text != keyword) fail_at(*line, first, expected + ", found " + describe(first.text));
    if (keyword != "start") {
      if (line->tokens.size() < 2)
        fail_end_of_line(*line, "expected ':' after '" + std::string(keyword) + "'");
      if (line->tokens[1].text != ":")
        fail_at(*line, line->tokens[1],
                "expected ':' after '" + std::string(keyword) + "', found " +
                    describe(line->tokens[1].text));
    }
    return *line;
  }

  // A count or a list of names starting at tokens[first]; a count n names the items "0".."n-1".
  void read_names(const Line& line,
                  std::size_t first,
                  const std::string& what,  // e.g. "state", "action of agent '0'"
                  std::size_t limit,
                  NameTable& out) {
    const std::vector<Token>& tokens = line.tokens;
    if (first >= tokens.size())
      fail_end_of_line(line, "expected the number of " + what + "s or their names");
    const Token& head = tokens[first];
    if (tokens.size() == first + 1 && is_digit(head.text.front())) {
      const std::optional<std::size_t> n = io::parse_index(head.text);
      if (!n)
        fail_at(
            line, head,
            "expected the number of " + what + "s (a whole number), found " + describe(head.text));
      if (*n == 0) fail_at(line, head, "expected at least one " + what + ", found 0");
      if (*n > limit)
        fail_at(line, head,
                "expected at most " + std::to_string(limit) + " " + what + "s, found " +
                    describe(head.text));
      out.names.reserve(*n);
      for (std::size_t i = 0; i < *n; ++i) out.names.push_back(std::to_string(i));
      return;
    }
    if (tokens.size() - first > limit)
      fail_at(line, tokens[first + limit],
              "expected at most " + std::to_string(limit) + " " + what + "s, found more");
    out.names.reserve(tokens.size() - first);
    for (std::size_t i = first; i < tokens.size(); ++i) {
      const Token& t = tokens[i];
      if (!is_identifier(t.text))
        fail_at(line, t,
                "expected a " + what +
                    " name (a letter followed by letters, digits, '-' or '_'), found " +
                    describe(t.text));
      const auto [it, inserted] = out.index.emplace(t.text, out.names.size());
      if (!inserted)
        fail_at(line, t,
                "expected distinct " + what + " names, found " + describe(t.text) + " twice");
      out.names.emplace_back(t.text);
    }
  }

  void parse_agents() {
    const Line& line = expect_header("agents");
    NameTable agents;
    read_names(line, 2, "agent", kMaxAgents, agents);
    agents_.resize(agents.names.size());
    for (std::size_t i = 0; i < agents_.size(); ++i) agents_[i].name = std::move(agents.names[i]);
    actions_.resize(agents_.size());
    observations_.resize(agents_.size());
    agents_where_ = {line.number, line.tokens[0].column};
    reader_.consume();
  }

  // The single number after `keyword:`.
  const Token& single_value(const Line& line, const std::string& what) {
    if (line.tokens.size() < 3)
      fail_end_of_line(line,
                       "expected " + what + " after '" + std::string(line.tokens[0].text) + ":'");
    if (line.tokens.size() > 3)
      fail_at(line, line.tokens[3],
              "expected the end of the line after " + what + ", found " +
                  describe(line.tokens[3].text));
    return line.tokens[2];
  }

  void parse_discount() {
    const Line& line = expect_header("discount");
    const Token& t = single_value(line, "the discount factor");
    const std::optional<double> d = io::parse_number(t.text);
    if (!d) fail_at(line, t, "expected the discount factor (a number), found " + describe(t.text));
    if (!(*d >= 0.0 && *d <= 1.0))
      fail_at(line, t, "expected a discount factor in [0, 1], found " + describe(t.text));
    discount_ = *d;
    reader_.consume();
  }

  void parse_values() {
    const Line& line = expect_header("values");
    const Token& t = single_value(line, "'reward' or 'cost'");
    if (t.text == "reward") {
      values_ = ValueSense::kReward;
    } else if (t.text == "cost") {
      values_ = ValueSense::kCost;
    } else if (t.text == "rewards" || t.text == "costs") {
      // Written by some tools (pomdp-solve's ejs examples); the meaning is unambiguous.
      values_ = t.text == "rewards" ? ValueSense::kReward : ValueSense::kCost;
      warn({line.number, t.column}, "'values: " + std::string(t.text) +
                                        "' is not standard; read as 'values: " +
                                        std::string(t.text.substr(0, t.text.size() - 1)) + "'");
    } else {
      fail_at(line, t, "expected 'reward' or 'cost' after 'values:', found " + describe(t.text));
    }
    reader_.consume();
  }

  void parse_states() {
    const Line& line = expect_header("states");
    read_names(line, 2, "state", kMaxStates, states_);
    states_where_ = {line.number, line.tokens[0].column};
    reader_.consume();
  }

  // A state written as a name or an index (no wildcard).
  std::size_t resolve_state(const Line& line, const Token& t, const char* role, bool allow_any) {
    if (t.text == "*") {
      if (allow_any) return kAny;
      fail_at(line, t, std::string("expected a ") + role + " name or index, found '*'");
    }
    if (is_digit(t.text.front())) {
      const std::optional<std::size_t> i = io::parse_index(t.text);
      if (!i)
        fail_at(line, t,
                std::string("expected a ") + role + " name or index, found " + describe(t.text));
      if (*i >= states_.names.size())
        fail_at(line, t,
                std::string(role) + " index " + describe(t.text) + " out of range: expected 0.." +
                    std::to_string(states_.names.size() - 1));
      return *i;
    }
    const auto it = states_.index.find(t.text);
    if (it == states_.index.end())
      fail_at(line, t,
              std::string("expected a ") + role + " name or index, found unknown state " +
                  describe(t.text));
    return it->second;
  }

  // `start:` + vector | `uniform` | one state, `start include:` / `start exclude:` + states.
  void parse_start_line() {
    const Line& line = expect_header("start");
    start_where_ = {line.number, line.tokens[0].column};
    std::size_t first = 1;
    std::optional<bool> include;  // `start include:` (true) or `start exclude:` (false)
    if (line.tokens.size() > 1 &&
        (line.tokens[1].text == "include" || line.tokens[1].text == "exclude")) {
      include = line.tokens[1].text == "include";
      first = 2;
    }
    if (line.tokens.size() <= first) fail_end_of_line(line, "expected ':' after 'start'");
    if (line.tokens[first].text != ":")
      fail_at(line, line.tokens[first],
              "expected ':', 'include:' or 'exclude:' after 'start', found " +
                  describe(line.tokens[first].text));
    ++first;
    if (include) {
      if (line.tokens.size() <= first) fail_end_of_line(line, "expected a list of states");
      start_over_states(line, first, *include, "state");
      reader_.consume();
    } else if (line.tokens.size() > first) {
      start_on_header_line(line, first);
      reader_.consume();
    } else {
      start_on_next_lines(line);
    }
  }

  // A uniform start over the states listed from token `first` on (include) or over the others
  // (exclude).
  void start_over_states(const Line& line, std::size_t first, bool include, const char* role) {
    const std::size_t n = states_.names.size();
    std::vector<bool> listed(n, false);
    std::size_t count = 0;
    for (std::size_t i = first; i < line.tokens.size(); ++i) {
      const std::size_t q = resolve_state(line, line.tokens[i], role, false);
      if (!listed[q]) ++count;
      listed[q] = true;
    }
    const std::size_t support = include ? count : n - count;
    if (support == 0)
      fail_at(line, line.tokens[0],
              "'start exclude:' excludes every state: expected at least one left");
    start_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    for (std::size_t q = 0; q < n; ++q)
      if (listed[q] == include)
        start_[static_cast<Eigen::Index>(q)] = 1.0 / static_cast<double>(support);
  }

  // Forms on the `start:` line itself: `uniform`, one state, the vector, or several states.
  void start_on_header_line(const Line& line, std::size_t first) {
    const std::size_t n = states_.names.size();
    const auto nq = static_cast<Eigen::Index>(n);
    const Token& t = line.tokens[first];
    if (line.tokens.size() == first + 1) {
      if (t.text == "uniform") {
        start_ = Eigen::VectorXd::Constant(nq, 1.0 / static_cast<double>(n));
      } else {
        start_ = Eigen::VectorXd::Zero(nq);
        start_[static_cast<Eigen::Index>(resolve_state(line, t, "start state", false))] = 1.0;
      }
      return;
    }
    if (io::parse_number(t.text)) {
      warn(start_where_, "start vector on the 'start:' line; MADP expects it on the next line");
      start_ = Eigen::VectorXd::Zero(nq);
      std::size_t filled = 0;
      read_numbers_into_start(line, first, filled);
      if (filled != n)
        fail_end_of_line(line, "expected " + std::to_string(n) +
                                   " start probabilities (one per state), found " +
                                   std::to_string(filled) + " and then");
      return;
    }
    warn(start_where_,
         "several states after 'start:'; read as 'start include:' (a uniform start over them)");
    start_over_states(line, first, true, "start state");
  }

  // `start:` alone: `uniform` or the vector follows on the next line(s).
  void start_on_next_lines(const Line& line) {
    const std::size_t n = states_.names.size();
    const auto nq = static_cast<Eigen::Index>(n);
    const int header_line = line.number;
    reader_.consume();
    const Line* next = reader_.peek();
    const std::string expected = "expected 'uniform' or " + std::to_string(n) +
                                 " start probabilities on the line after 'start:' (line " +
                                 std::to_string(header_line) + ")";
    if (next == nullptr) fail(reader_.end_location(), expected + ", found end of input");
    if (next->tokens[0].text == "uniform") {
      if (next->tokens.size() > 1)
        fail_at(*next, next->tokens[1],
                "expected the end of the line after 'uniform', found " +
                    describe(next->tokens[1].text));
      start_ = Eigen::VectorXd::Constant(nq, 1.0 / static_cast<double>(n));
      reader_.consume();
      return;
    }
    if (!io::parse_number(next->tokens[0].text))
      fail_at(*next, next->tokens[0], expected + ", found " + describe(next->tokens[0].text));
    // MADP reads the vector as a matrix of rows: allow it to wrap over several lines.
    start_ = Eigen::VectorXd::Zero(nq);
    std::size_t filled = 0;
    SourceLocation last_end;
    while ((next = reader_.peek()) != nullptr && io::parse_number(next->tokens[0].text)) {
      read_numbers_into_start(*next, 0, filled);
      last_end = {next->number, next->end_column};
      reader_.consume();
    }
    if (filled != n)
      fail(last_end, "expected " + std::to_string(n) +
                         " start probabilities (one per state), found " + std::to_string(filled));
  }

  void read_numbers_into_start(const Line& line, std::size_t first, std::size_t& filled) {
    for (std::size_t i = first; i < line.tokens.size(); ++i) {
      const Token& t = line.tokens[i];
      const std::optional<double> v = io::parse_number(t.text);
      if (!v)
        fail_at(line, t, "expected a start probability (a number), found " + describe(t.text));
      if (filled >= static_cast<std::size_t>(start_.size()))
        fail_at(line, t,
                "expected " + std::to_string(start_.size()) +
                    " start probabilities (one per state), found more");
      start_[static_cast<Eigen::Index>(filled++)] = *v;
    }
  }

  // `actions:` / `observations:` followed by exactly one line per agent.
  void parse_agent_lines(bool actions) {
    const char* keyword = actions ? "actions" : "observations";
    const Line& header = expect_header(keyword);
    if (header.tokens.size() > 2)
      fail_at(header, header.tokens[2],
              std::string("expected the ") + keyword + " of agent '" + agents_[0].name +
                  "' on the next line (one line per agent), found " +
                  describe(header.tokens[2].text));
    const int header_line = header.number;
    reader_.consume();
    const std::size_t n = agents_.size();
    for (std::size_t k = 0; k < n; ++k) {
      const Line* line = reader_.peek();
      const std::string expected = "expected " + std::to_string(n) + " lines after '" + keyword +
                                   ":' (line " + std::to_string(header_line) +
                                   "), one per agent, found " + std::to_string(k);
      if (line == nullptr) fail(reader_.end_location(), expected + " before the end of input");
      const std::string_view head = line->tokens[0].text;
      if (head == "observations" || head == "T" || head == "O" || head == "R")
        fail_at(*line, line->tokens[0], expected + " before " + describe(head));
      std::vector<NameTable>& tables = actions ? actions_ : observations_;
      read_names(
          *line, 0,
          std::string(actions ? "action" : "observation") + " of agent '" + agents_[k].name + "'",
          kMaxChoices, tables[k]);
      if (actions)
        agents_[k].actions = tables[k].names;
      else
        agents_[k].observations = tables[k].names;
      reader_.consume();
    }
  }

  void make_builder() {
    // Bound the joint sizes before the builder allocates anything proportional to them.
    auto joint_size = [&](bool actions) {
      std::size_t size = 1;
      for (const AgentSpec& a : agents_) {
        const std::size_t r = actions ? a.actions.size() : a.observations.size();
        if (size > kMaxJoint / r)
          fail(agents_where_, std::string("model too large: more than ") +
                                  std::to_string(kMaxJoint) + " joint " +
                                  (actions ? "actions" : "observations"));
        size *= r;
      }
      return size;
    };
    const std::size_t na = joint_size(true);
    const std::size_t nz = joint_size(false);
    const std::size_t nq = states_.names.size();
    if (nq > kMaxPairs / na || nz > kMaxPairs / na)
      fail(states_where_, "model too large: " + std::to_string(nq) + " states, " +
                              std::to_string(na) + " joint actions and " + std::to_string(nz) +
                              " joint observations (|Q|·|A| and |Z|·|A| " + "must stay below " +
                              std::to_string(kMaxPairs) + ")");
    builder_.emplace(file_, agents_, states_.names, states_where_, limits_);
  }

  // ---- T / O / R entries ----------------------------------------------------------------------

  // Splits tokens[2..] at ':' tokens. A trailing ':' (the row/matrix forms) leaves no empty
  // segment; an empty segment elsewhere is an error naming what belongs there.
  void split(const Line& line, const char* const* roles, std::size_t num_roles) {
    segments_.clear();
    trailing_colon_ = line.tokens.size() > 2 && line.tokens.back().text == ":";
    std::size_t start = 2;
    for (std::size_t i = 2; i <= line.tokens.size(); ++i) {
      const bool at_end = i == line.tokens.size();
      if (!at_end && line.tokens[i].text != ":") continue;
      if (i == start) {
        if (at_end) break;  // trailing ':' or nothing after the keyword's ':'
        const std::size_t k = std::min(segments_.size(), num_roles - 1);
        fail_at(line, line.tokens[i], std::string("expected ") + roles[k] + ", found ':'");
      }
      segments_.push_back(Segment{start, i - start});
      start = i + 1;
    }
    if (segments_.empty())
      fail_end_of_line(line, std::string("expected ") + roles[0] + " after '" +
                                 std::string(line.tokens[0].text) + ":'");
    if (segments_.size() > num_roles) {
      const Segment& extra = segments_[num_roles];
      fail_at(line, line.tokens[extra.begin - 1],
              std::string("expected the end of the line after ") + roles[num_roles - 1] +
                  ", found ':'");
    }
  }

  // One state token in a segment of its own.
  std::size_t state_segment(const Line& line, const Segment& s, const char* role) {
    if (s.count > 1)
      fail_at(line, line.tokens[s.begin + 1],
              std::string("expected ':' after the ") + role + ", found " +
                  describe(line.tokens[s.begin + 1].text));
    return resolve_state(line, line.tokens[s.begin], role, true);
  }

  // Part `agent` of a per-agent joint action/observation: a name, an index or `*`.
  std::size_t resolve_part(const Line& line, const Token& t, std::size_t agent, bool actions) {
    if (t.text == "*") return kAny;
    const NameTable& table = actions ? actions_[agent] : observations_[agent];
    const char* what = actions ? "action" : "observation";
    // Only a message needs it: this runs for every part of every entry (15% of a 6 MB load).
    auto whose = [&] { return std::string(what) + " of agent '" + agents_[agent].name + "'"; };
    if (is_digit(t.text.front())) {
      const std::optional<std::size_t> i = io::parse_index(t.text);
      if (!i)
        fail_at(line, t,
                "expected an " + whose() + " (a name, an index or '*'), found " + describe(t.text));
      if (*i >= table.names.size())
        fail_at(line, t,
                std::string(what) + " index " + describe(t.text) + " out of range for agent '" +
                    agents_[agent].name + "': expected 0.." +
                    std::to_string(table.names.size() - 1));
      return *i;
    }
    const auto it = table.index.find(t.text);
    if (it == table.index.end())
      fail_at(line, t,
              "expected an " + whose() + " (a name, an index or '*'), found unknown name " +
                  describe(t.text));
    return it->second;
  }

  // A joint action/observation from `count` tokens starting at tokens[begin].
  void joint_tokens(
      const Line& line, std::size_t begin, std::size_t count, bool actions, JointPattern& out) {
    const std::size_t n = agents_.size();
    const JointSpace& space = actions ? builder_->joint_actions() : builder_->joint_observations();
    const char* what = actions ? "joint action" : "joint observation";
    const Token& first = line.tokens[begin];
    if (count == 1 && (n > 1 || first.text == "*")) {
      out.per_agent = false;
      if (first.text == "*") {
        out.joint = kAny;
        return;
      }
      const std::optional<std::size_t> i =
          is_digit(first.text.front()) ? io::parse_index(first.text) : std::nullopt;
      if (!i)
        fail_at(line, first,
                std::string("expected a ") + what + " (a joint index, '*' or " + std::to_string(n) +
                    " parts, one per agent), found " + describe(first.text));
      if (*i >= space.size())
        fail_at(line, first,
                std::string(what) + " index " + describe(first.text) +
                    " out of range: expected 0.." + std::to_string(space.size() - 1));
      out.joint = *i;
      return;
    }
    if (count != n)
      fail_at(line, first,
              std::string("expected a ") + what + " (a joint index, '*' or " + std::to_string(n) +
                  " parts, one per agent), found " + std::to_string(count) + " parts");
    out.per_agent = true;
    out.parts.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      out.parts[k] = resolve_part(line, line.tokens[begin + k], k, actions);
  }

  double number_token(const Line& line, const Token& t, const char* what) {
    const std::optional<double> v = io::parse_number(t.text);
    if (!v)
      fail_at(line, t, std::string("expected ") + what + " (a number), found " + describe(t.text));
    return *v;
  }

  // The final number of an entry: its own segment after ':', or the last token of the previous
  // segment when the writer left the ':' out (Cassandra style). Returns the tokens left for the
  // previous segment.
  // `number_where_` is set to the number's place, where "outside [0, 1]" should point.
  std::size_t final_number(const Line& line, std::size_t full, const char* what, double& value) {
    if (segments_.size() == full) {
      const Segment& s = segments_.back();
      if (s.count > 1)
        fail_at(line, line.tokens[s.begin + 1],
                std::string("expected the end of the line after ") + what + ", found " +
                    describe(line.tokens[s.begin + 1].text));
      value = number_token(line, line.tokens[s.begin], what);
      number_where_ = {line.number, line.tokens[s.begin].column};
      return segments_[full - 2].count;
    }
    const Segment& s = segments_.back();  // segments_.size() == full - 1
    if (trailing_colon_) fail_end_of_line(line, std::string("expected ") + what);
    // One token cannot be both the last position and the number: the number is missing.
    if (s.count == 1) fail_end_of_line(line, std::string("expected ':' and ") + what);
    const Token& t = line.tokens[s.begin + s.count - 1];
    value = number_token(line, t, what);
    number_where_ = {line.number, t.column};
    return s.count - 1;
  }

  void parse_entry(const Line& line) {
    const Token& head = line.tokens[0];
    if (head.text != "T" && head.text != "O" && head.text != "R") {
      if (io::parse_number(head.text))
        fail_at(line, head,
                "expected 'T:', 'O:' or 'R:', found the number " + describe(head.text) +
                    " (no entry before it takes a row or matrix, or it has too many rows)");
      fail_at(line, head, "expected 'T:', 'O:' or 'R:', found " + describe(head.text));
    }
    if (line.tokens.size() < 2)
      fail_end_of_line(line, "expected ':' after '" + std::string(head.text) + "'");
    if (line.tokens[1].text != ":")
      fail_at(line, line.tokens[1],
              "expected ':' after '" + std::string(head.text) + "', found " +
                  describe(line.tokens[1].text));
    if (head.text == "T")
      parse_transition(line);
    else if (head.text == "O")
      parse_observation(line);
    else
      parse_reward(line);
  }

  void parse_transition(const Line& line) {
    static constexpr const char* kRoles[] = {"a joint action", "a state", "a successor state",
                                             "a probability"};
    split(line, kRoles, 4);
    const Segment& sja = segments_[0];
    joint_tokens(line, sja.begin, sja.count, true, ja_);
    const std::size_t nq = builder_->num_states();
    if (segments_.size() == 1) {  // T: ja  + matrix | uniform | identity
      const int header = line.number;
      reader_.consume();
      const MatrixKind kind = matrix_kind(header, nq, nq, "T", true, true);
      if (kind == MatrixKind::kUniform) {
        each_ja([&](std::size_t a) {
          builder_->set_transition(a, kAny, kAny, 1.0 / static_cast<double>(nq), uniform_where_);
        });
      } else if (kind == MatrixKind::kIdentity) {
        each_ja([&](std::size_t a) {
          builder_->set_transition(a, kAny, kAny, 0.0, uniform_where_);
          for (std::size_t q = 0; q < nq; ++q)
            builder_->set_transition(a, q, q, 1.0, uniform_where_);
        });
      } else {
        read_rows(header, nq, nq, "T", "successor state",
                  [&](std::size_t r, std::size_t c, double v, SourceLocation w) {
                    each_ja([&](std::size_t a) { builder_->set_transition(a, r, c, v, w); });
                  });
      }
      return;
    }
    const std::size_t q = state_segment(line, segments_[1], "state");
    if (segments_.size() == 2) {  // T: ja : s  + row | uniform
      const int header = line.number;
      reader_.consume();
      const MatrixKind kind = matrix_kind(header, 1, nq, "T", true, false);
      if (kind == MatrixKind::kUniform) {
        each_ja([&](std::size_t a) {
          builder_->set_transition(a, q, kAny, 1.0 / static_cast<double>(nq), uniform_where_);
        });
      } else {
        read_rows(header, 1, nq, "T", "successor state",
                  [&](std::size_t, std::size_t c, double v, SourceLocation w) {
                    each_ja([&](std::size_t a) { builder_->set_transition(a, q, c, v, w); });
                  });
      }
      return;
    }
    double p = 0.0;
    const std::size_t left = final_number(line, 4, "the probability", p);
    if (left > 1)
      fail_at(line, line.tokens[segments_[2].begin + 1],
              "expected ':' after the successor state, found " +
                  describe(line.tokens[segments_[2].begin + 1].text));
    const std::size_t q2 =
        resolve_state(line, line.tokens[segments_[2].begin], "successor state", true);
    each_ja([&](std::size_t a) { builder_->set_transition(a, q, q2, p, number_where_); });
    reader_.consume();
  }

  void parse_observation(const Line& line) {
    static constexpr const char* kRoles[] = {"a joint action", "a successor state",
                                             "a joint observation", "a probability"};
    split(line, kRoles, 4);
    const Segment& sja = segments_[0];
    joint_tokens(line, sja.begin, sja.count, true, ja_);
    const std::size_t nq = builder_->num_states();
    const std::size_t nz = builder_->num_joint_observations();
    if (segments_.size() == 1) {  // O: ja  + matrix | uniform
      const int header = line.number;
      reader_.consume();
      const MatrixKind kind = matrix_kind(header, nq, nz, "O", true, false);
      if (kind == MatrixKind::kUniform) {
        each_ja([&](std::size_t a) {
          builder_->set_observation(a, kAny, kAny, 1.0 / static_cast<double>(nz), uniform_where_);
        });
      } else {
        read_rows(header, nq, nz, "O", "joint observation",
                  [&](std::size_t r, std::size_t c, double v, SourceLocation w) {
                    each_ja([&](std::size_t a) { builder_->set_observation(a, r, c, v, w); });
                  });
      }
      return;
    }
    const std::size_t q2 = state_segment(line, segments_[1], "successor state");
    if (segments_.size() == 2) {  // O: ja : s'  + row | uniform
      const int header = line.number;
      reader_.consume();
      const MatrixKind kind = matrix_kind(header, 1, nz, "O", true, false);
      if (kind == MatrixKind::kUniform) {
        each_ja([&](std::size_t a) {
          builder_->set_observation(a, q2, kAny, 1.0 / static_cast<double>(nz), uniform_where_);
        });
      } else {
        read_rows(header, 1, nz, "O", "joint observation",
                  [&](std::size_t, std::size_t c, double v, SourceLocation w) {
                    each_ja([&](std::size_t a) { builder_->set_observation(a, q2, c, v, w); });
                  });
      }
      return;
    }
    double p = 0.0;
    const std::size_t left = final_number(line, 4, "the probability", p);
    joint_tokens(line, segments_[2].begin, left, false, jo_);
    each_ja([&](std::size_t a) {
      jo_.for_each(builder_->joint_observations(),
                   [&](std::size_t z) { builder_->set_observation(a, q2, z, p, number_where_); });
    });
    reader_.consume();
  }

  void parse_reward(const Line& line) {
    static constexpr const char* kRoles[] = {"a joint action", "a state", "a successor state",
                                             "a joint observation", "a value"};
    split(line, kRoles, 5);
    const Segment& sja = segments_[0];
    joint_tokens(line, sja.begin, sja.count, true, ja_);
    if (segments_.size() == 1)
      fail_end_of_line(
          line, "expected ':' and a state after the joint action (R has no whole-matrix form)");
    const std::size_t nq = builder_->num_states();
    const std::size_t nz = builder_->num_joint_observations();
    const SourceLocation where{line.number, head_column(line)};
    const std::size_t q = state_segment(line, segments_[1], "state");
    if (segments_.size() == 2) {  // R: ja : s  + |S|×|Z| matrix
      const int header = line.number;
      reader_.consume();
      matrix_kind(header, nq, nz, "R", false, false);
      read_rows(header, nq, nz, "R", "joint observation",
                [&](std::size_t r, std::size_t c, double v, SourceLocation) {
                  add_rewards(1, q,
                              [&](std::size_t a) { builder_->set_reward(a, q, r, c, v, where); });
                });
      return;
    }
    if (segments_.size() == 3) {  // R: ja : s : s'  + row over joint observations
      const std::size_t q2 = state_segment(line, segments_[2], "successor state");
      const int header = line.number;
      reader_.consume();
      matrix_kind(header, 1, nz, "R", false, false);
      read_rows(header, 1, nz, "R", "joint observation",
                [&](std::size_t, std::size_t c, double v, SourceLocation) {
                  add_rewards(1, q,
                              [&](std::size_t a) { builder_->set_reward(a, q, q2, c, v, where); });
                });
      return;
    }
    const std::size_t q2 = state_segment(line, segments_[2], "successor state");
    double value = 0.0;
    const std::size_t left = final_number(line, 5, "the value", value);
    joint_tokens(line, segments_[3].begin, left, false, jo_);
    add_rewards(jo_.calls(builder_->joint_observations()), q, [&](std::size_t a) {
      jo_.for_each(builder_->joint_observations(),
                   [&](std::size_t z) { builder_->set_reward(a, q, q2, z, value, number_where_); });
    });
    reader_.consume();
  }

  // ---- rows and matrices ----------------------------------------------------------------------

  enum class MatrixKind { kNumbers, kUniform, kIdentity };

  // Looks at the line after a row/matrix header: `uniform`, `identity` (consumed), or numbers
  // (left for read_rows).
  MatrixKind matrix_kind(int header,
                         std::size_t rows,
                         std::size_t cols,
                         const char* what,
                         bool allow_uniform,
                         bool allow_identity) {
    const Line* next = reader_.peek();
    const std::string shape =
        rows == 1 ? "a row of " + std::to_string(cols) + " numbers"
                  : "a " + std::to_string(rows) + "×" + std::to_string(cols) + " matrix";
    std::string expected = "expected " + shape;
    if (allow_uniform) expected += allow_identity ? ", 'uniform' or 'identity'" : " or 'uniform'";
    expected += std::string(" for the ") + what + " entry of line " + std::to_string(header);
    if (next == nullptr) fail(reader_.end_location(), expected + ", found end of input");
    const Token& t = next->tokens[0];
    const bool uniform = t.text == "uniform" && allow_uniform;
    const bool identity = t.text == "identity" && allow_identity;
    if (uniform || identity) {
      if (next->tokens.size() > 1)
        fail_at(*next, next->tokens[1],
                "expected the end of the line after " + describe(t.text) + ", found " +
                    describe(next->tokens[1].text));
      uniform_where_ = {next->number, t.column};
      reader_.consume();
      return uniform ? MatrixKind::kUniform : MatrixKind::kIdentity;
    }
    if (!io::parse_number(t.text)) fail_at(*next, t, expected + ", found " + describe(t.text));
    return MatrixKind::kNumbers;
  }

  // Exactly `rows` lines of exactly `cols` numbers; fn(row, col, value, where) for each.
  template <typename Fn>
  void read_rows(int header,
                 std::size_t rows,
                 std::size_t cols,
                 const char* what,
                 const char* col_word,
                 Fn&& fn) {
    for (std::size_t r = 0; r < rows; ++r) {
      const Line* line = reader_.peek();
      const std::string expected =
          "expected " + std::to_string(rows) + (rows == 1 ? " row" : " rows") + " of " +
          std::to_string(cols) + " numbers for the " + what + " entry of line " +
          std::to_string(header) + ", found " + std::to_string(r) + " rows and then ";
      if (line == nullptr) fail(reader_.end_location(), expected + "end of input");
      if (!io::parse_number(line->tokens[0].text))
        fail_at(*line, line->tokens[0], expected + describe(line->tokens[0].text));
      const std::vector<Token>& tokens = line->tokens;
      if (tokens.size() > cols)
        fail_at(*line, tokens[cols],
                "expected " + std::to_string(cols) + " numbers in this row (one per " + col_word +
                    "), found more");
      for (std::size_t c = 0; c < tokens.size(); ++c) {
        const std::optional<double> v = io::parse_number(tokens[c].text);
        if (!v) fail_at(*line, tokens[c], "expected a number, found " + describe(tokens[c].text));
        fn(r, c, *v, SourceLocation{line->number, tokens[c].column});
      }
      if (tokens.size() < cols)
        fail_end_of_line(*line, "expected " + std::to_string(cols) +
                                    " numbers in this row (one per " + col_word + "), found " +
                                    std::to_string(tokens.size()));
      reader_.consume();
    }
  }

  template <typename Fn>
  void each_ja(Fn&& fn) {
    ja_.for_each(builder_->joint_actions(), fn);
  }

  // The builder bounds T and O entries itself; reward rules are bounded here, per-agent wildcards
  // being the one way a short line turns into many rules. (The builder's reduction indexes rules
  // by how they name the row, so their cost no longer grows with wildcard rules × |Q|·|A|.)
  template <typename Fn>
  void add_rewards(std::size_t per_ja, std::size_t /*q*/, Fn&& fn) {
    const std::size_t calls = ja_.calls(builder_->joint_actions());
    const std::size_t room = ModelBuilder::kMaxEntries - reward_rules_;
    if (per_ja > room || calls > room / per_ja)
      fail(current_where(), "model too large: more than " +
                                std::to_string(ModelBuilder::kMaxEntries) +
                                " reward entries after expanding wildcards");
    reward_rules_ += calls * per_ja;
    each_ja(fn);
  }

  SourceLocation current_where() {
    const Line* line = reader_.peek();
    return line == nullptr ? reader_.end_location() : SourceLocation{line->number, 1};
  }

  static int head_column(const Line& line) { return line.tokens[0].column; }

  std::string file_;
  ModelLimits limits_;
  LineReader reader_;
  std::vector<Diagnostic> warnings_;

  std::vector<AgentSpec> agents_;
  std::vector<NameTable> actions_;
  std::vector<NameTable> observations_;
  NameTable states_;
  SourceLocation agents_where_;
  SourceLocation states_where_;
  double discount_ = 1.0;
  ValueSense values_ = ValueSense::kReward;
  Eigen::VectorXd start_;
  SourceLocation start_where_;

  std::optional<ModelBuilder> builder_;
  std::vector<Segment> segments_;
  JointPattern ja_;
  JointPattern jo_;
  SourceLocation uniform_where_;
  SourceLocation number_where_;
  bool trailing_colon_ = false;
  std::size_t reward_rules_ = 0;
};

}  // namespace

LoadedModel parse_dpomdp(std::string_view text,
                         const std::string& file,
                         const ModelLimits& limits) {
  DpomdpParser parser(text, file, limits);
  return parser.parse();
}

}  // namespace beliefguard
