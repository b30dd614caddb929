#include "beliefguard/model/model_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace beliefguard {
namespace {

std::vector<std::size_t> radices_of(const std::vector<AgentSpec>& agents, bool actions) {
  std::vector<std::size_t> radices;
  radices.reserve(agents.size());
  for (const AgentSpec& agent : agents)
    radices.push_back(actions ? agent.actions.size() : agent.observations.size());
  return radices;
}

std::string format_number(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

struct ResolvedRow {
  double sum = 0.0;
  std::uint32_t last_seq = 0;
  SourceLocation where;
  bool written = false;
};
static_assert(sizeof(ResolvedRow) <= 24, "kBytesPerStateAction counts two rows of 24 bytes");

// The reward reduction's index: one group per state and per joint action (RuleGroup below).
constexpr std::size_t kBytesPerRuleGroup = 256;

// What a list of names holds: the strings and, past the small-string buffer, their characters.
long double name_bytes(const std::vector<std::string>& names) {
  long double total = 0;
  for (const std::string& name : names)
    total += ModelBuilder::kBytesPerName + (name.size() > 15 ? 2.0L * (name.size() + 1) : 0.0L);
  return total;
}

std::string megabytes(long double bytes) {
  return std::to_string(static_cast<unsigned long long>((bytes + (1 << 20) - 1) / (1 << 20))) +
         " MB";
}

}  // namespace

std::string ModelLimits::describe() const {
  return megabytes(static_cast<long double>(max_bytes)) + " (BELIEFGUARD_MAX_MODEL_MB)";
}

ModelBuilder::ModelBuilder(std::string file,
                           std::vector<AgentSpec> agents,
                           std::vector<std::string> states,
                           SourceLocation where,
                           ModelLimits limits)
    : file_(std::move(file)),
      agents_(std::move(agents)),
      states_(std::move(states)),
      joint_actions_(radices_of(agents_, true)),
      joint_observations_(radices_of(agents_, false)),
      limits_(limits) {
  if (states_.empty()) throw_input_error(file_, where, "the model has no states");
  for (const AgentSpec& agent : agents_) {
    if (agent.actions.empty())
      throw_input_error(file_, where, "agent " + quote(agent.name) + " has no actions");
    if (agent.observations.empty())
      throw_input_error(file_, where, "agent " + quote(agent.name) + " has no observations");
  }
  // Keys are (ja·|Q| + row)·max(|Q|,|Z|) + col in 64 bits; refuse sizes that would overflow.
  const long double span =
      static_cast<long double>(joint_actions_.size()) * static_cast<long double>(states_.size()) *
      static_cast<long double>(std::max(states_.size(), joint_observations_.size()));
  if (span > 1.0e18L)
    throw_input_error(file_, where,
                      "model too large: " + std::to_string(joint_actions_.size()) +
                          " joint actions, " + std::to_string(states_.size()) + " states, " +
                          std::to_string(joint_observations_.size()) + " joint observations");
  // What the model holds whatever its entries say: names, the start vector, and per (state, joint
  // action) the T and O rows' bookkeeping and R(q,a); O's column index per joint observation.
  const auto nq = static_cast<long double>(states_.size());
  const auto na = static_cast<long double>(joint_actions_.size());
  const auto nz = static_cast<long double>(joint_observations_.size());
  long double base = name_bytes(states_) + nq * 2 * sizeof(double) +
                     nq * na * kBytesPerStateAction + nz * na * sizeof(double);
  for (const AgentSpec& agent : agents_)
    base += name_bytes(agent.actions) + name_bytes(agent.observations);
  if (base > static_cast<long double>(limits_.max_bytes))
    throw_input_error(file_, where,
                      "model too large: " + std::to_string(states_.size()) + " states x " +
                          std::to_string(joint_actions_.size()) + " joint actions need about " +
                          megabytes(base) + ", more than the model memory limit of " +
                          limits_.describe());
  bytes_ = static_cast<std::size_t>(base);
  start_ = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(states_.size()),
                                     1.0 / static_cast<double>(states_.size()));
}

void ModelBuilder::set_start(Eigen::VectorXd start, SourceLocation where) {
  if (static_cast<std::size_t>(start.size()) != states_.size())
    throw_input_error(file_, where,
                      "start distribution has " + std::to_string(start.size()) +
                          " entries, expected " + std::to_string(states_.size()));
  for (Eigen::Index i = 0; i < start.size(); ++i) check_probability(start[i], where);
  start_ = std::move(start);
  start_where_ = where;
  has_start_ = true;
}

void ModelBuilder::charge(std::size_t bytes, SourceLocation where, const char* what) {
  if (bytes > limits_.max_bytes - std::min(bytes_, limits_.max_bytes))
    throw_input_error(file_, where,
                      std::string("model too large: ") + what +
                          " need more than the model memory limit of " + limits_.describe());
  bytes_ += bytes;
}

void ModelBuilder::reserve_entries(std::vector<Entry>& into, std::size_t count) {
  const std::size_t needed = into.size() + count;
  if (needed <= into.capacity()) return;
  // Doubling, but never past what the limit still allows: capacity stays inside the budget.
  const std::size_t affordable = needed + (limits_.max_bytes - bytes_) / kBytesPerEntry;
  into.reserve(std::min(std::max(needed, 2 * into.capacity()), affordable));
}

void ModelBuilder::check_index(std::size_t index,
                               std::size_t size,
                               const char* what,
                               SourceLocation where) const {
  if (index != kAny && index >= size)
    throw_input_error(file_, where,
                      std::string(what) + " index " + std::to_string(index) +
                          " out of range (there are " + std::to_string(size) + ")");
}

void ModelBuilder::check_probability(double p, SourceLocation where) const {
  if (!(p >= 0.0 && p <= 1.0 + kRowTolerance))
    throw_input_error(file_, where, "probability " + format_number(p) + " is outside [0, 1]");
}

void ModelBuilder::expand(std::vector<Entry>& into,
                          std::size_t ja,
                          std::size_t row,
                          std::size_t col,
                          std::size_t rows,
                          std::size_t cols,
                          double value,
                          SourceLocation where) {
  const std::size_t na = joint_actions_.size();
  const std::size_t count =
      (ja == kAny ? na : 1) * (row == kAny ? rows : 1) * (col == kAny ? cols : 1);
  if (transition_entries_.size() + observation_entries_.size() + count > kMaxEntries)
    throw_input_error(file_, where,
                      "model too large: more than " + std::to_string(kMaxEntries) +
                          " transition/observation entries after expanding wildcards");
  charge(count * kBytesPerEntry, where, "the entries written up to here (wildcards expanded)");
  reserve_entries(into, count);
  const std::uint32_t seq = ++seq_;
  const std::size_t a0 = ja == kAny ? 0 : ja, a1 = ja == kAny ? na : ja + 1;
  const std::size_t r0 = row == kAny ? 0 : row, r1 = row == kAny ? rows : row + 1;
  const std::size_t c0 = col == kAny ? 0 : col, c1 = col == kAny ? cols : col + 1;
  const std::uint64_t width = std::max(states_.size(), joint_observations_.size());
  for (std::size_t a = a0; a < a1; ++a)
    for (std::size_t r = r0; r < r1; ++r)
      for (std::size_t c = c0; c < c1; ++c)
        into.push_back(Entry{(static_cast<std::uint64_t>(a) * states_.size() + r) * width + c, seq,
                             value, where});
}

void ModelBuilder::set_transition(
    std::size_t ja, std::size_t q, std::size_t q2, double p, SourceLocation where) {
  check_index(ja, joint_actions_.size(), "joint action", where);
  check_index(q, states_.size(), "state", where);
  check_index(q2, states_.size(), "successor state", where);
  check_probability(p, where);
  expand(transition_entries_, ja, q, q2, states_.size(), states_.size(), p, where);
}

void ModelBuilder::set_observation(
    std::size_t ja, std::size_t q2, std::size_t jz, double p, SourceLocation where) {
  check_index(ja, joint_actions_.size(), "joint action", where);
  check_index(q2, states_.size(), "state", where);
  check_index(jz, joint_observations_.size(), "joint observation", where);
  check_probability(p, where);
  expand(observation_entries_, ja, q2, jz, states_.size(), joint_observations_.size(), p, where);
}

void ModelBuilder::set_reward(std::size_t ja,
                              std::size_t q,
                              std::size_t q2,
                              std::size_t jz,
                              double value,
                              SourceLocation where) {
  check_index(ja, joint_actions_.size(), "joint action", where);
  check_index(q, states_.size(), "state", where);
  check_index(q2, states_.size(), "successor state", where);
  check_index(jz, joint_observations_.size(), "joint observation", where);
  if (!std::isfinite(value))
    throw_input_error(file_, where, "reward " + format_number(value) + " is not finite");
  if (reward_rules_.empty()) {
    const long double groups =
        static_cast<long double>(states_.size() + joint_actions_.size()) * kBytesPerRuleGroup;
    charge(groups > static_cast<long double>(limits_.max_bytes)
               ? std::numeric_limits<std::size_t>::max()
               : static_cast<std::size_t>(groups),
           where, "the reward reduction's index over the states and joint actions");
  }
  charge(kBytesPerRewardRule, where, "the reward rules up to here");
  reward_rules_.push_back(RewardRule{ja, q, q2, jz, value, ++seq_});
}

namespace {

// One (row, col, value) per key after "last write wins", plus per-row sums and the row's
// last-written location, for a family of per-joint-action matrices.
struct Resolved {
  std::vector<std::vector<Eigen::Triplet<double>>> triplets;  // [ja]
  std::vector<ResolvedRow> rows;                              // [ja·|Q| + row]
};

// Orders entries by key, equal keys in write order: what std::stable_sort gives, in linear time.
// Files write an entry per line, mostly row after row (T) or one row per joint action of a
// wildcard (O), so a counting sort by row (ja·|Q| + row) leaves each row's few entries in order
// or nearly; a merge sort of 330 000 entries was a third of fireFighting_2_4_3's build.
template <typename EntryT>
void sort_by_key(std::vector<EntryT>& entries, std::size_t rows, std::uint64_t width) {
  const auto by_key = [](const EntryT& x, const EntryT& y) { return x.key < y.key; };
  if (std::is_sorted(entries.begin(), entries.end(), by_key)) return;
  std::vector<std::size_t> next(rows + 1, 0);  // first slot of each row in `sorted`
  for (const EntryT& e : entries) ++next[e.key / width + 1];
  std::partial_sum(next.begin(), next.end(), next.begin());
  std::vector<EntryT> sorted(entries.size());
  for (const EntryT& e : entries) sorted[next[e.key / width]++] = e;
  // next[r] is now the end of row r; sort inside each row, keeping the write order of equal keys.
  constexpr std::size_t kInsertionLimit = 32;  // beyond, a quadratic sort could be made to crawl
  std::size_t begin = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    const auto first = sorted.begin() + static_cast<std::ptrdiff_t>(begin);
    const auto last = sorted.begin() + static_cast<std::ptrdiff_t>(next[r]);
    begin = next[r];
    if (last - first > static_cast<std::ptrdiff_t>(kInsertionLimit)) {
      std::stable_sort(first, last, by_key);
      continue;
    }
    for (auto i = first + 1; i < last; ++i)
      for (auto j = i; j != first && by_key(*j, *(j - 1)); --j) std::iter_swap(j, j - 1);
  }
  entries.swap(sorted);
}

template <typename EntryT>
Resolved resolve(std::vector<EntryT>& entries,
                 std::size_t na,
                 std::size_t nq,
                 std::uint64_t width) {
  sort_by_key(entries, na * nq, width);
  Resolved out;
  out.triplets.resize(na);
  out.rows.resize(na * nq);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (i + 1 < entries.size() && entries[i + 1].key == entries[i].key) continue;  // overwritten
    const EntryT& e = entries[i];
    const std::uint64_t row_key = e.key / width;  // ja·|Q| + row
    const auto col = static_cast<Eigen::Index>(e.key % width);
    const std::size_t ja = static_cast<std::size_t>(row_key / nq);
    const auto row = static_cast<Eigen::Index>(row_key % nq);
    ResolvedRow& r = out.rows[row_key];
    r.written = true;
    r.sum += e.value;
    if (e.seq >= r.last_seq) {
      r.last_seq = e.seq;
      r.where = e.where;
    }
    if (e.value != 0.0) out.triplets[ja].emplace_back(row, col, e.value);
  }
  std::vector<EntryT>().swap(entries);
  return out;
}

}  // namespace

namespace {

// The reward rules that name one kind of row, in write order. Small groups are scanned from the
// newest rule back; large ones index the newest rule per (q', z), per q', per z and for "all",
// so the last match is the largest of four look-ups.
struct RuleGroup {
  static constexpr std::size_t kScanLimit = 8;
  std::vector<std::uint32_t> rules;
  std::int64_t cover_all = -1;  // newest rule with q' = * and z = *
  bool indexed = false;
  std::unordered_map<std::uint64_t, std::uint32_t> exact;
  std::unordered_map<std::size_t, std::uint32_t> by_q2, by_z;

  template <typename Rule>
  void finalize(const std::vector<Rule>& all, std::size_t nz) {
    for (std::uint32_t i : rules) {
      const Rule& r = all[i];
      const bool any_q2 = r.q2 == ModelBuilder::kAny, any_z = r.jz == ModelBuilder::kAny;
      if (any_q2 && any_z) cover_all = i;
    }
    if (rules.size() <= kScanLimit) return;
    indexed = true;
    for (std::uint32_t i :
         rules) {  // in write order: later assignments overwrite, so the newest stays
      const Rule& r = all[i];
      const bool any_q2 = r.q2 == ModelBuilder::kAny, any_z = r.jz == ModelBuilder::kAny;
      if (!any_q2 && !any_z)
        exact[static_cast<std::uint64_t>(r.q2) * nz + r.jz] = i;
      else if (!any_q2)
        by_q2[r.q2] = i;
      else if (!any_z)
        by_z[r.jz] = i;
    }
  }

  template <typename Rule>
  std::int64_t last_match(const std::vector<Rule>& all,
                          std::size_t q2,
                          std::size_t z,
                          std::size_t nz) const {
    if (!indexed) {
      for (std::size_t k = rules.size(); k-- > 0;) {
        const Rule& r = all[rules[k]];
        if ((r.q2 == ModelBuilder::kAny || r.q2 == q2) && (r.jz == ModelBuilder::kAny || r.jz == z))
          return rules[k];
      }
      return -1;
    }
    // An empty index is skipped: hashing the key costs as much as a hit (this runs for every
    // (q, a, q', z) a group covers).
    std::int64_t best = cover_all;
    if (!exact.empty())
      if (auto it = exact.find(static_cast<std::uint64_t>(q2) * nz + z); it != exact.end())
        best = std::max<std::int64_t>(best, it->second);
    if (!by_q2.empty())
      if (auto it = by_q2.find(q2); it != by_q2.end())
        best = std::max<std::int64_t>(best, it->second);
    if (!by_z.empty())
      if (auto it = by_z.find(z); it != by_z.end()) best = std::max<std::int64_t>(best, it->second);
    return best;
  }
};

// Every row of a resolved T or O sums to 1, else an error at the earliest line among the bad rows
// (a row never written names `end_where`).
void check_rows(const Resolved& resolved,
                const Mpomdp& m,
                const char* kind,
                const char* row_word,
                const std::string& file,
                SourceLocation end_where) {
  const std::size_t nq = m.states.size();
  const ResolvedRow* worst = nullptr;
  std::size_t worst_index = 0;
  for (std::size_t i = 0; i < resolved.rows.size(); ++i) {
    const ResolvedRow& r = resolved.rows[i];
    if (r.written && std::abs(r.sum - 1.0) <= ModelBuilder::kRowTolerance) continue;
    const int line = r.written ? r.where.line : std::numeric_limits<int>::max();
    const int best = worst == nullptr ? 0
                     : worst->written ? worst->where.line
                                      : std::numeric_limits<int>::max();
    if (worst == nullptr || line < best) {
      worst = &r;
      worst_index = i;
    }
  }
  if (worst == nullptr) return;
  const std::size_t ja = worst_index / nq;
  const std::size_t row = worst_index % nq;
  const std::string what = std::string(kind) + " row for action " + quote(m.joint_action_name(ja)) +
                           ", " + row_word + " " + quote(m.states[row]);
  if (!worst->written)
    throw_input_error(file, end_where, what + " is never given (every row must sum to 1)");
  throw_input_error(file, worst->where,
                    what + " sums to " + format_number(worst->sum) + ", not 1 (tolerance " +
                        format_number(ModelBuilder::kRowTolerance) + ")");
}

// One sparse matrix per joint action from the resolved triplets.
template <typename Matrix>
std::vector<Matrix> matrices(const Resolved& resolved, std::size_t rows, std::size_t cols) {
  std::vector<Matrix> out(resolved.triplets.size());
  for (std::size_t a = 0; a < out.size(); ++a) {
    out[a].resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    out[a].setFromTriplets(resolved.triplets[a].begin(), resolved.triplets[a].end());
    out[a].makeCompressed();
  }
  return out;
}

// R(q,a) = Σ_q' T(q,a,q') Σ_z O(q',a,z) R(q,a,q',z), where R(q,a,q',z) is the value of the last
// rule matching (a,q,q',z). Rules are grouped by how they name the row (a,q): the row itself, the
// action only, the state only, or neither; the last match is the newest of the groups' answers,
// and each group answers in O(1) once indexed (RuleGroup).
template <typename Rule>
Eigen::MatrixXd reward_matrix(const std::vector<Rule>& rules, const Mpomdp& m) {
  const std::size_t nq = m.states.size();
  const std::size_t na = m.joint_actions.size();
  const std::size_t nz = m.joint_observations.size();
  Eigen::MatrixXd reward =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nq), static_cast<Eigen::Index>(na));
  if (rules.empty()) return reward;
  constexpr std::size_t kAny = ModelBuilder::kAny;
  std::unordered_map<std::uint64_t, RuleGroup> by_row;
  std::vector<RuleGroup> by_action(na), by_state(nq);
  RuleGroup global;
  for (std::uint32_t i = 0; i < rules.size(); ++i) {
    const Rule& r = rules[i];
    RuleGroup& g = r.ja != kAny && r.q != kAny ? by_row[static_cast<std::uint64_t>(r.ja) * nq + r.q]
                   : r.ja != kAny              ? by_action[r.ja]
                   : r.q != kAny               ? by_state[r.q]
                                               : global;
    g.rules.push_back(i);
  }
  for (auto& [key, g] : by_row) g.finalize(rules, nz);
  for (RuleGroup& g : by_action) g.finalize(rules, nz);
  for (RuleGroup& g : by_state) g.finalize(rules, nz);
  global.finalize(rules, nz);

  std::vector<const RuleGroup*> groups;
  for (std::size_t a = 0; a < na; ++a) {
    const Eigen::SparseMatrix<double, Eigen::RowMajor> obs_rows = m.observations[a];
    const TransitionMatrix& trans = m.transitions[a];
    for (std::size_t q = 0; q < nq; ++q) {
      groups.clear();
      if (auto it = by_row.find(static_cast<std::uint64_t>(a) * nq + q); it != by_row.end())
        groups.push_back(&it->second);
      if (!by_action[a].rules.empty()) groups.push_back(&by_action[a]);
      if (!by_state[q].rules.empty()) groups.push_back(&by_state[q]);
      if (!global.rules.empty()) groups.push_back(&global);
      if (groups.empty()) continue;
      std::int64_t newest = -1, newest_cover_all = -1;
      for (const RuleGroup* g : groups) {
        newest = std::max<std::int64_t>(newest, g->rules.back());
        newest_cover_all = std::max(newest_cover_all, g->cover_all);
      }
      double total = 0.0;
      if (newest_cover_all == newest) {
        // The newest rule covers every (q', z): R(q,a) = value · Σ_q' T Σ_z O.
        for (TransitionMatrix::InnerIterator t(trans, static_cast<Eigen::Index>(q)); t; ++t)
          total += t.value() * obs_rows.row(t.col()).sum();
        reward(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(a)) =
            rules[static_cast<std::size_t>(newest)].value * total;
        continue;
      }
      for (TransitionMatrix::InnerIterator t(trans, static_cast<Eigen::Index>(q)); t; ++t) {
        const auto q2 = static_cast<std::size_t>(t.col());
        double inner = 0.0;
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator o(obs_rows, t.col()); o;
             ++o) {
          std::int64_t best = -1;
          for (const RuleGroup* g : groups)
            best = std::max(best, g->last_match(rules, q2, static_cast<std::size_t>(o.col()), nz));
          if (best >= 0) inner += o.value() * rules[static_cast<std::size_t>(best)].value;
        }
        total += t.value() * inner;
      }
      reward(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(a)) = total;
    }
  }
  return reward;
}

}  // namespace

Mpomdp ModelBuilder::build() && {
  const std::size_t nq = states_.size();
  const std::size_t na = joint_actions_.size();
  const std::size_t nz = joint_observations_.size();
  const std::uint64_t width = std::max(nq, nz);

  Mpomdp m;
  m.agents = std::move(agents_);
  m.states = std::move(states_);
  m.joint_actions = joint_actions_;
  m.joint_observations = joint_observations_;
  m.discount = discount_;
  m.values = values_;

  // Start vector: used as written, but it must be a distribution.
  const double start_sum = start_.sum();
  if (std::abs(start_sum - 1.0) > kRowTolerance)
    throw_input_error(file_, has_start_ ? start_where_ : end_where_,
                      "start distribution sums to " + format_number(start_sum) + ", not 1");
  m.start = std::move(start_);

  {  // one family at a time: its bookkeeping is gone before the next one's is made
    const Resolved t = resolve(transition_entries_, na, nq, width);
    check_rows(t, m, "T", "state", file_, end_where_);
    m.transitions = matrices<TransitionMatrix>(t, nq, nq);
  }
  {
    const Resolved o = resolve(observation_entries_, na, nq, width);
    check_rows(o, m, "O", "successor state", file_, end_where_);
    m.observations = matrices<ObservationMatrix>(o, nq, nz);
  }
  m.reward = reward_matrix(reward_rules_, m);
  return m;
}

}  // namespace beliefguard
