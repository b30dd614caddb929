// Cassandra `.pomdp` reader (docs/design.md §6): free-form tokens into ModelBuilder calls, one
// agent. Linear in the input, bounded in memory, and every rejection names FILE:LINE:COL.
#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <limits>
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

constexpr std::size_t kAny = ModelBuilder::kAny;
/// No count (`states: N`) above this is believable, whatever the file size.
constexpr std::size_t kMaxCount = 10'000'000;
/// A count generates N names (tens of bytes each) from a few digits, so it is also bounded by the
/// file size: a real model with N states spells out far more than N/64 bytes of rows.
constexpr std::size_t kCountFloor = 65'536;
constexpr std::size_t kCountPerInputByte = 64;

enum class TokenKind { kWord, kColon, kEnd };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;
  SourceLocation where;

  bool is(std::string_view word) const { return kind == TokenKind::kWord && text == word; }
};

int clamp_to_int(std::size_t v) {
  return v > static_cast<std::size_t>(std::numeric_limits<int>::max())
             ? std::numeric_limits<int>::max()
             : static_cast<int>(v);
}

/// What a diagnostic shows for a token: quoted, shortened (a hostile token may be megabytes).
std::string describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::kEnd:
      return "end of input";
    case TokenKind::kColon:
      return "':'";
    case TokenKind::kWord:
      break;
  }
  return quote(t.text);
}

/// Words that start a preamble item or an entry, plus the grammar's other keywords: none can name
/// anything (as in Cassandra's lexer), which keeps name lists and `start: uniform` unambiguous.
bool is_keyword(std::string_view w) {
  static constexpr std::string_view kKeywords[] = {
      "discount", "values", "states", "actions", "observations", "start",  "include", "exclude",
      "T",        "O",      "R",      "uniform", "identity",     "reward", "cost"};
  return std::find(std::begin(kKeywords), std::end(kKeywords), w) != std::end(kKeywords);
}

/// Tokens are `:` or maximal runs of other non-blank bytes; `#` comments run to end of line.
/// One token of lookahead, produced on demand so memory does not grow with the input.
class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file) : text_(text), file_(file) {
    // A UTF-8 byte-order mark (editors on Windows add one) is not part of the first token.
    if (text_.starts_with("\xEF\xBB\xBF")) pos_ = line_start_ = 3;
    advance();
  }

  const Token& peek() const { return ahead_; }
  Token next() {
    Token t = ahead_;
    advance();
    return t;
  }

 private:
  SourceLocation here() const {
    return SourceLocation{clamp_to_int(line_), clamp_to_int(pos_ - line_start_ + 1)};
  }

  static bool is_blank(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
  }

  void advance() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++pos_;
        ++line_;
        line_start_ = pos_;
      } else if (is_blank(c)) {
        ++pos_;
      } else if (c == '#') {
        const std::size_t eol = text_.find('\n', pos_);
        pos_ = eol == std::string_view::npos ? text_.size() : eol;
      } else {
        break;
      }
    }
    if (pos_ >= text_.size()) {
      ahead_ = Token{TokenKind::kEnd, {}, here()};
      return;
    }
    const SourceLocation where = here();
    if (text_[pos_] == ':') {
      ahead_ = Token{TokenKind::kColon, text_.substr(pos_, 1), where};
      ++pos_;
      return;
    }
    const std::size_t begin = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (is_blank(c) || c == ':' || c == '#') break;
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f) {
        static constexpr char kHex[] = "0123456789abcdef";
        const std::string code = {'0', 'x', kHex[u >> 4], kHex[u & 0xf]};
        throw_input_error(file_, here(), "expected text, found control character " + code);
      }
      ++pos_;
    }
    ahead_ = Token{TokenKind::kWord, text_.substr(begin, pos_ - begin), where};
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t line_start_ = 0;
  Token ahead_;
};

/// States, actions or observations: names (views into the input) or generated "0".."N-1".
struct NameSet {
  NameSet(const char* what_in, const char* a_what_in, const char* plural_in)
      : what(what_in), a_what(a_what_in), plural(plural_in) {}

  const char* what;    // "state", "action", "observation"
  const char* a_what;  // "a state", "an action", ... for messages
  const char* plural;
  bool given = false;
  SourceLocation where;
  std::vector<std::string> names;
  std::unordered_map<std::string_view, std::size_t> index;  // only for named lists
};

class PomdpParser {
 public:
  PomdpParser(std::string_view text, const std::string& file, const ModelLimits& limits)
      : text_(text), file_(file), limits_(limits), lex_(text, file) {}

  LoadedModel parse() {
    while (true) {
      const Token t = lex_.next();
      if (t.kind == TokenKind::kEnd) break;
      if (t.is("T") || t.is("O") || t.is("R")) {
        begin_entries(t);
        if (t.text == "T")
          parse_transition(t);
        else if (t.text == "O")
          parse_observation(t);
        else
          parse_reward(t);
        continue;
      }
      if (builder_) {
        if (t.is("discount") || t.is("values") || t.is("states") || t.is("actions") ||
            t.is("observations") || t.is("start"))
          fail(t.where, "'" + std::string(t.text) +
                            "' must come before the first T/O/R entry (line " +
                            std::to_string(first_entry_.line) + ")");
        fail(t.where,
             "expected an entry 'T:', 'O:' or 'R:', found " + describe(t) +
                 (looks_like_number(t) ? " (too many numbers in the entry before it?)" : ""));
      }
      if (t.is("discount")) {
        parse_discount(t);
      } else if (t.is("values")) {
        parse_values(t);
      } else if (t.is("states")) {
        parse_names(t, states_);
      } else if (t.is("actions")) {
        parse_names(t, actions_);
      } else if (t.is("observations")) {
        parse_names(t, observations_);
      } else if (t.is("start")) {
        parse_start(t);
      } else {
        fail(t.where,
             "expected a preamble item (discount:, values:, states:, actions:, observations:, "
             "start:) or an "
             "entry (T:, O:, R:), found " +
                 describe(t));
      }
    }
    const SourceLocation end = lex_.peek().where;
    begin_entries(lex_.peek());
    builder_->set_end_location(end);
    LoadedModel out{std::move(*builder_).build(), std::move(warnings_)};
    return out;
  }

 private:
  [[noreturn]] void fail(SourceLocation where, const std::string& message) const {
    throw_input_error(file_, where, message);
  }
  void warn(SourceLocation where, std::string message) {
    warnings_.push_back(Diagnostic{Severity::kWarning, file_, where, std::move(message)});
  }

  static bool looks_like_number(const Token& t) {
    return t.kind == TokenKind::kWord && io::parse_number(t.text).has_value();
  }

  void expect_colon(const Token& after) {
    const Token t = lex_.next();
    if (t.kind != TokenKind::kColon)
      fail(t.where, "expected ':' after " + describe(after) + ", found " + describe(t));
  }

  void check_not_given(const Token& kw, bool given, SourceLocation first) const {
    if (given)
      fail(kw.where, "'" + std::string(kw.text) + ":' given twice (first at line " +
                         std::to_string(first.line) + ")");
  }

  double expect_number(const char* what) {
    const Token t = lex_.next();
    if (t.kind == TokenKind::kWord)
      if (const std::optional<double> v = io::parse_number(t.text)) return *v;
    fail(t.where, std::string("expected ") + what + ", found " + describe(t));
  }

  // ---- preamble ----

  void parse_discount(const Token& kw) {
    check_not_given(kw, has_discount_, discount_where_);
    expect_colon(kw);
    const Token t = lex_.peek();
    const double d = expect_number("a discount factor (a number in [0, 1])");
    if (!(d >= 0.0 && d <= 1.0))
      fail(t.where, "expected a discount factor in [0, 1], found " + describe(t));
    discount_ = d;
    has_discount_ = true;
    discount_where_ = kw.where;
  }

  void parse_values(const Token& kw) {
    check_not_given(kw, has_values_, values_where_);
    expect_colon(kw);
    const Token t = lex_.next();
    if (t.is("reward")) {
      values_ = ValueSense::kReward;
    } else if (t.is("cost")) {
      values_ = ValueSense::kCost;
    } else if (t.is("rewards")) {
      // ejs4–ejs6 write this; other tools read it as `reward`.
      values_ = ValueSense::kReward;
      warn(t.where, "'values: rewards' is not in the grammar; read as 'values: reward'");
    } else {
      fail(t.where, "expected 'reward' or 'cost' after 'values:', found " + describe(t));
    }
    has_values_ = true;
    values_where_ = kw.where;
  }

  std::size_t count_limit() const {
    return std::min(kMaxCount, kCountFloor + kCountPerInputByte * text_.size());
  }

  void parse_names(const Token& kw, NameSet& set) {
    check_not_given(kw, set.given, set.where);
    expect_colon(kw);
    set.given = true;
    set.where = kw.where;
    const Token& first = lex_.peek();
    if (first.kind == TokenKind::kWord && !first.text.empty() && first.text.front() >= '0' &&
        first.text.front() <= '9') {
      const Token t = lex_.next();
      const std::optional<std::size_t> n = io::parse_index(t.text);
      if (!n)
        fail(t.where, std::string("expected a number of ") + set.plural +
                          " or a list of names, found " + describe(t));
      if (*n == 0) fail(t.where, std::string("expected at least one ") + set.what + ", found 0");
      if (*n > count_limit())
        fail(t.where, std::string("too many ") + set.plural + ": " + excerpt(t.text) +
                          " (at most " + std::to_string(count_limit()) + " in a file of " +
                          std::to_string(text_.size()) + " bytes)");
      // Each state also costs its rows in the builder: refuse before generating the names.
      const std::size_t per_name =
          ModelBuilder::kBytesPerName +
          (&set == &states_ ? ModelBuilder::kBytesPerStateAction + 2 * sizeof(double) : 0);
      if (*n > limits_.max_bytes / per_name)
        fail(t.where, std::string("model too large: ") + std::to_string(*n) + " " + set.plural +
                          " need more than the model memory limit of " + limits_.describe());
      set.names.reserve(*n);
      for (std::size_t i = 0; i < *n; ++i) set.names.push_back(std::to_string(i));
      return;
    }
    while (lex_.peek().kind == TokenKind::kWord && !is_keyword(lex_.peek().text)) {
      const Token t = lex_.next();
      check_name(t, set);
      const auto [it, inserted] = set.index.emplace(t.text, set.names.size());
      if (!inserted)
        fail(t.where, std::string("duplicate ") + set.what + " name " + describe(t) + " (it is " +
                          set.what + " " + std::to_string(it->second) + ")");
      set.names.emplace_back(t.text);
    }
    if (set.names.empty())
      fail(lex_.peek().where, std::string("expected a number of ") + set.plural +
                                  " or a list of names, found " + describe(lex_.peek()));
  }

  void check_name(const Token& t, const NameSet& set) const {
    const char c = t.text.front();
    // A leading digit, sign or dot reads as an index or number elsewhere in the file.
    if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == '*')
      fail(t.where, std::string("expected ") + set.a_what +
                        " name (a word not starting with a digit, sign, '.' "
                        "or '*'), found " +
                        describe(t));
  }

  /// `start: <|Q| numbers> | uniform | <state name or index>`, `start include: <states>`,
  /// `start exclude: <states>`.
  void parse_start(const Token& kw) {
    check_not_given(kw, has_start_, start_where_);
    if (!states_.given) fail(kw.where, "'start' must come after 'states:' (it is over the states)");
    has_start_ = true;
    start_where_ = kw.where;
    const std::size_t nq = states_.names.size();
    const Token& after = lex_.peek();
    if (after.is("include") || after.is("exclude")) {
      const Token mode = lex_.next();
      expect_colon(mode);
      std::vector<char> member(nq, 0);
      std::size_t listed = 0;
      bool all = false;  // `*`: filled once after the loop, so a run of `*` stays linear
      while (lex_.peek().kind == TokenKind::kWord && !is_keyword(lex_.peek().text)) {
        const std::size_t q = parse_ref(states_);
        ++listed;
        if (q == kAny)
          all = true;
        else
          member[q] = 1;
      }
      if (all) std::fill(member.begin(), member.end(), 1);
      if (listed == 0)
        fail(lex_.peek().where, "expected a list of states after 'start " + std::string(mode.text) +
                                    ":', found " + describe(lex_.peek()));
      if (mode.text == "exclude")
        for (char& m : member) m = m == 0 ? 1 : 0;
      set_uniform_start(member, kw.where, "'start exclude:' leaves no state");
      return;
    }
    expect_colon(kw);
    const Token& first = lex_.peek();
    if (first.is("uniform")) {
      lex_.next();
      start_ =
          Eigen::VectorXd::Constant(static_cast<Eigen::Index>(nq), 1.0 / static_cast<double>(nq));
      return;
    }
    if (first.kind == TokenKind::kWord && !is_keyword(first.text) && !looks_like_number(first)) {
      // One state name is in the grammar; several (light_maze) are read as uniform over them.
      std::vector<char> member(nq, 0);
      std::size_t listed = 0;
      while (lex_.peek().kind == TokenKind::kWord && !is_keyword(lex_.peek().text)) {
        const std::size_t q = parse_ref(states_);
        if (q == kAny) fail(start_where_, "'*' is not a start state; use 'start: uniform'");
        member[q] = 1;
        ++listed;
      }
      if (listed > 1)
        warn(kw.where, "'start:' lists " + std::to_string(listed) +
                           " states (the grammar allows one); read as uniform over them");
      set_uniform_start(member, kw.where, "");
      return;
    }
    // Numbers: |Q| probabilities, or one integer naming a state.
    std::vector<double> values;
    std::vector<Token> tokens;
    while (looks_like_number(lex_.peek()) && values.size() <= nq) {
      tokens.push_back(lex_.next());
      values.push_back(*io::parse_number(tokens.back().text));
    }
    if (values.size() == nq) {
      start_ = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(nq));
      return;
    }
    if (values.size() == 1) {
      if (const std::optional<std::size_t> q = io::parse_index(tokens[0].text)) {
        if (*q >= nq)
          fail(tokens[0].where, "state index " + std::to_string(*q) + " out of range (there are " +
                                    std::to_string(nq) + " states)");
        start_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(nq));
        start_[static_cast<Eigen::Index>(*q)] = 1.0;
        return;
      }
    }
    const SourceLocation at = values.size() > nq ? tokens.back().where : lex_.peek().where;
    fail(at, "expected a start distribution of " + std::to_string(nq) +
                 " probabilities, 'uniform' or a state, found " +
                 (values.size() > nq ? std::string("more numbers") : describe(lex_.peek())) +
                 " after " + std::to_string(std::min(values.size(), nq)) + " number(s)");
  }

  void set_uniform_start(const std::vector<char>& member,
                         SourceLocation where,
                         const char* empty_message) {
    const auto count = static_cast<std::size_t>(std::count(member.begin(), member.end(), 1));
    if (count == 0) fail(where, empty_message);
    start_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(member.size()));
    for (std::size_t q = 0; q < member.size(); ++q)
      if (member[q] != 0) start_[static_cast<Eigen::Index>(q)] = 1.0 / static_cast<double>(count);
  }

  /// Called at the first entry (or the end of input): the preamble must be complete.
  void begin_entries(const Token& at) {
    if (builder_) return;
    std::string missing;
    for (const NameSet* s : {&states_, &actions_, &observations_})
      if (!s->given) missing += std::string(missing.empty() ? "" : ", ") + "'" + s->plural + ":'";
    if (!has_values_) missing += std::string(missing.empty() ? "" : ", ") + "'values:'";
    if (!missing.empty())
      fail(at.where, "expected a complete preamble before " +
                         (at.kind == TokenKind::kEnd ? std::string("the end of input")
                                                     : "the first entry " + describe(at)) +
                         ", missing " + missing);
    if (!has_discount_) warn(at.where, "no 'discount:' in the preamble; using discount 1.0");
    const std::size_t nq = states_.names.size();
    const std::size_t na = actions_.names.size();
    // Every (a, q) needs its own T and O row, each at least one stored entry: more rows than the
    // builder's entry budget can never load, so refuse them before anything is allocated per row.
    if (na > ModelBuilder::kMaxEntries / 2 / nq)
      fail(at.where, "model too large: " + std::to_string(na) + " actions x " + std::to_string(nq) +
                         " states need more than " + std::to_string(ModelBuilder::kMaxEntries) +
                         " rows");
    first_entry_ = at.where;
    std::vector<AgentSpec> agents;
    // docs/design.md §1: agents a file does not name are called by their index.
    agents.push_back(AgentSpec{"0", actions_.names, observations_.names});
    builder_.emplace(file_, std::move(agents), states_.names, at.where, limits_);
    builder_->set_discount(discount_);
    builder_->set_values(values_);
    if (has_start_) builder_->set_start(start_, start_where_);
    t_touched_.per_action.assign(na, 0);
    o_touched_.per_action.assign(na, 0);
  }

  // ---- entries ----

  /// A name, an index or `*` (kAny), range-checked here so the error points at the token.
  std::size_t parse_ref(const NameSet& set) {
    const Token t = lex_.next();
    if (t.kind == TokenKind::kWord) {
      if (t.text == "*") return kAny;
      const char c = t.text.front();
      if (c >= '0' && c <= '9') {
        const std::optional<std::size_t> i = io::parse_index(t.text);
        if (!i)
          fail(t.where,
               std::string("expected ") + set.a_what + " index, name or '*', found " + describe(t));
        if (*i >= set.names.size())
          fail(t.where, std::string(set.what) + " index " + excerpt(t.text) +
                            " out of range (there are " + std::to_string(set.names.size()) + " " +
                            set.plural + ")");
        return *i;
      }
      if (const auto it = set.index.find(t.text); it != set.index.end()) return it->second;
      if (!is_keyword(t.text) && !looks_like_number(t))
        fail(t.where, std::string("unknown ") + set.what + " " + describe(t));
    }
    fail(t.where,
         std::string("expected ") + set.a_what + " name, index or '*', found " + describe(t));
  }

  bool next_is_colon() const { return lex_.peek().kind == TokenKind::kColon; }

  /// The optional `:` some writers put before the final number (POMDPFiles.jl's symbolic dialect).
  void skip_optional_colon() {
    if (next_is_colon()) lex_.next();
  }

  /// Which actions' T (or O) matrices have been written to, in O(1) per write.
  struct Touched {
    bool all = false;
    std::size_t count = 0;
    std::vector<char> per_action;

    bool untouched(std::size_t ja) const {
      if (all) return false;
      return ja == kAny ? count == 0 : per_action[ja] == 0;
    }
    void touch(std::size_t ja) {
      if (ja == kAny) {
        all = true;
      } else if (per_action[ja] == 0) {
        per_action[ja] = 1;
        ++count;
      }
    }
  };

  // A zero written before anything else in that action's matrix changes nothing (unspecified = 0),
  // and the `T: * : * : * 0.0` resets that POMDPFiles.jl and TagAvoid open with would otherwise
  // store |A|·|Q|² entries (3.8 million for TagAvoid).
  void put_t(std::size_t a, std::size_t q, std::size_t q2, double p, SourceLocation where) {
    if (p == 0.0 && t_touched_.untouched(a)) return;
    builder_->set_transition(a, q, q2, p, where);
    t_touched_.touch(a);
  }
  void put_o(std::size_t a, std::size_t q2, std::size_t z, double p, SourceLocation where) {
    if (p == 0.0 && o_touched_.untouched(a)) return;
    builder_->set_observation(a, q2, z, p, where);
    o_touched_.touch(a);
  }

  // R rules are one per number read, so the input's length bounds them; the builder indexes them
  // by how they name the row, so many `*` rules do not multiply the reduction's cost.
  void put_r(
      std::size_t a, std::size_t q, std::size_t q2, std::size_t z, double v, SourceLocation where) {
    builder_->set_reward(a, q, q2, z, v, where);
  }

  /// Reads `count` numbers, calling `put(i, value, where)` for the i-th; `what()` names the entry
  /// when it is short (built only then: names can be long).
  template <typename What, typename Put>
  void read_numbers(std::size_t count, What what, Put put) {
    for (std::size_t i = 0; i < count; ++i) {
      const Token t = lex_.next();
      std::optional<double> v;
      if (t.kind == TokenKind::kWord) v = io::parse_number(t.text);
      if (!v)
        fail(t.where, "expected " + std::to_string(count) + " numbers in " + what() + ", found " +
                          describe(t) + " after " + std::to_string(i));
      put(i, *v, t.where);
    }
  }

  struct Ref {
    const NameSet* set;
    std::size_t index;  // or kAny
  };

  /// "the 'T: listen : tiger-left' entry (a row of 2)", for messages about short rows and matrices.
  static std::string entry_name(const Token& kw,
                                std::initializer_list<Ref> refs,
                                const std::string& shape) {
    std::string out = "the '" + std::string(kw.text) + ":";
    bool first = true;
    for (const Ref& r : refs) {
      out += first ? " " : " : ";
      out += r.index == kAny ? std::string("*") : excerpt(r.set->names[r.index]);
      first = false;
    }
    return out + "' entry (" + shape + ")";
  }
  static std::string row_of(std::size_t n) { return "a row of " + std::to_string(n); }
  static std::string matrix_of(std::size_t rows, std::size_t cols) {
    return "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
  }

  // T: a : s : s' [:] p  |  T: a : s <row|uniform>  |  T: a <matrix|identity|uniform>
  void parse_transition(const Token& kw) {
    expect_colon(kw);
    const std::size_t nq = states_.names.size();
    const std::size_t a = parse_ref(actions_);
    if (!next_is_colon()) {
      if (lex_.peek().is("identity")) {
        const Token t = lex_.next();
        put_t(a, kAny, kAny, 0.0, t.where);
        for (std::size_t q = 0; q < nq; ++q) put_t(a, q, q, 1.0, t.where);
        return;
      }
      if (lex_.peek().is("uniform")) {
        const Token t = lex_.next();
        put_t(a, kAny, kAny, 1.0 / static_cast<double>(nq), t.where);
        return;
      }
      read_numbers(
          nq * nq,
          [&] {
            return entry_name(kw, {{&actions_, a}}, matrix_of(nq, nq));
          },
          [&](std::size_t i, double p, SourceLocation where) {
            put_t(a, i / nq, i % nq, p, where);
          });
      return;
    }
    lex_.next();
    const std::size_t q = parse_ref(states_);
    if (!next_is_colon()) {
      if (lex_.peek().is("uniform")) {
        const Token t = lex_.next();
        put_t(a, q, kAny, 1.0 / static_cast<double>(nq), t.where);
        return;
      }
      read_numbers(
          nq,
          [&] {
            return entry_name(kw, {{&actions_, a}, {&states_, q}}, row_of(nq));
          },
          [&](std::size_t i, double p, SourceLocation where) { put_t(a, q, i, p, where); });
      return;
    }
    lex_.next();
    const std::size_t q2 = parse_ref(states_);
    skip_optional_colon();
    const double p = expect_number("a probability");
    put_t(a, q, q2, p, kw.where);
  }

  // O: a : s' : o [:] p  |  O: a : s' <row|uniform>  |  O: a <matrix|uniform>
  void parse_observation(const Token& kw) {
    expect_colon(kw);
    const std::size_t nq = states_.names.size();
    const std::size_t nz = observations_.names.size();
    const std::size_t a = parse_ref(actions_);
    if (!next_is_colon()) {
      if (lex_.peek().is("uniform")) {
        const Token t = lex_.next();
        put_o(a, kAny, kAny, 1.0 / static_cast<double>(nz), t.where);
        return;
      }
      read_numbers(
          nq * nz,
          [&] {
            return entry_name(kw, {{&actions_, a}}, matrix_of(nq, nz));
          },
          [&](std::size_t i, double p, SourceLocation where) {
            put_o(a, i / nz, i % nz, p, where);
          });
      return;
    }
    lex_.next();
    const std::size_t q2 = parse_ref(states_);
    if (!next_is_colon()) {
      if (lex_.peek().is("uniform")) {
        const Token t = lex_.next();
        put_o(a, q2, kAny, 1.0 / static_cast<double>(nz), t.where);
        return;
      }
      read_numbers(
          nz,
          [&] {
            return entry_name(kw, {{&actions_, a}, {&states_, q2}}, row_of(nz));
          },
          [&](std::size_t i, double p, SourceLocation where) { put_o(a, q2, i, p, where); });
      return;
    }
    lex_.next();
    const std::size_t z = parse_ref(observations_);
    skip_optional_colon();
    const double p = expect_number("a probability");
    put_o(a, q2, z, p, kw.where);
  }

  // R: a : s : s' : o [:] v  |  R: a : s : s' <row over o>  |  R: a : s <matrix s' x o>
  void parse_reward(const Token& kw) {
    expect_colon(kw);
    const std::size_t nq = states_.names.size();
    const std::size_t nz = observations_.names.size();
    const std::size_t a = parse_ref(actions_);
    if (!next_is_colon())
      fail(lex_.peek().where, "expected ':' and a state after the action of an R entry, found " +
                                  describe(lex_.peek()));
    lex_.next();
    const std::size_t q = parse_ref(states_);
    if (!next_is_colon()) {
      read_numbers(
          nq * nz,
          [&] {
            return entry_name(kw, {{&actions_, a}, {&states_, q}},
                              matrix_of(nq, nz) + " over successor states and observations");
          },
          [&](std::size_t i, double v, SourceLocation where) {
            put_r(a, q, i / nz, i % nz, v, where);
          });
      return;
    }
    lex_.next();
    const std::size_t q2 = parse_ref(states_);
    if (!next_is_colon()) {
      read_numbers(
          nz,
          [&] {
            return entry_name(kw, {{&actions_, a}, {&states_, q}, {&states_, q2}},
                              row_of(nz) + " over observations");
          },
          [&](std::size_t i, double v, SourceLocation where) { put_r(a, q, q2, i, v, where); });
      return;
    }
    lex_.next();
    const std::size_t z = parse_ref(observations_);
    skip_optional_colon();
    const double v = expect_number("a reward value");
    put_r(a, q, q2, z, v, kw.where);
  }

  std::string_view text_;
  const std::string& file_;
  ModelLimits limits_;
  Lexer lex_;
  std::vector<Diagnostic> warnings_;

  NameSet states_{"state", "a state", "states"};
  NameSet actions_{"action", "an action", "actions"};
  NameSet observations_{"observation", "an observation", "observations"};
  double discount_ = 1.0;
  bool has_discount_ = false;
  SourceLocation discount_where_;
  ValueSense values_ = ValueSense::kReward;
  bool has_values_ = false;
  SourceLocation values_where_;
  Eigen::VectorXd start_;
  bool has_start_ = false;
  SourceLocation start_where_;

  std::optional<ModelBuilder> builder_;  // exists once the first entry (or the end) is reached
  SourceLocation first_entry_;
  Touched t_touched_;
  Touched o_touched_;
};

}  // namespace

LoadedModel parse_pomdp(std::string_view text, const std::string& file, const ModelLimits& limits) {
  return PomdpParser(text, file, limits).parse();
}

}  // namespace beliefguard
