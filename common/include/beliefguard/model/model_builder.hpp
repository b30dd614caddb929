// Assembles an Mpomdp from the entries a parser reads, with the file formats' semantics:
// `*` wildcards, later entries overwrite earlier ones, unspecified = 0, rows checked to sum to 1.
// Shared by the Cassandra (.pomdp) and MADP (.dpomdp) parsers so both mean exactly the same thing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "beliefguard/model/diagnostic.hpp"
#include "beliefguard/model/mpomdp.hpp"

namespace beliefguard {

/// What reading one model may hold in memory (docs/limits.md). The parsers and the builder charge
/// everything that grows with the input (names, per-row bookkeeping, stored entries, reward rules,
/// the finished model) against `max_bytes` and refuse past it with an InputError at the line that
/// passed it, before allocating. A model is held in memory proportional to its states, its joint
/// actions and the entries the file writes (its non-zeros, plus zeros and overwrites written).
struct ModelLimits {
  /// 512 MiB: the largest real model here (MADP's fireFighting_2_4_3, 2025 states) needs 30 MB, a
  /// mission's largest (2^20 states, identity T) about 300 MB. load_model() takes
  /// BELIEFGUARD_MAX_MODEL_MB from the environment instead when it is set.
  static constexpr std::size_t kDefaultMaxBytes = std::size_t{512} << 20;
  std::size_t max_bytes = kDefaultMaxBytes;

  /// "512 MB (BELIEFGUARD_MAX_MODEL_MB)", for messages.
  std::string describe() const;
};

class ModelBuilder {
 public:
  /// Matches every index of that position (the files' `*`).
  static constexpr std::size_t kAny = std::numeric_limits<std::size_t>::max();
  /// Rows are accepted when they sum to 1 within this (pomdp-solve's tolerance).
  static constexpr double kRowTolerance = 1e-5;
  /// Bound on stored (wildcard-expanded) entries whatever the memory limit: write order is 32-bit.
  static constexpr std::size_t kMaxEntries = 40'000'000;
  // What the builder charges against ModelLimits, counting the finished model's share. Parsers
  // use the per-name and per-state figures to refuse a count such as `states: 10000000` before
  // generating its names.
  /// A name: the parser's copy and the model's.
  static constexpr std::size_t kBytesPerName = 2 * sizeof(std::string);
  /// A (state, joint action): its T and O rows' bookkeeping (24 bytes each) and R(q,a).
  static constexpr std::size_t kBytesPerStateAction = std::size_t{2} * 24 + sizeof(double);
  /// An entry: itself (32), its triplet (16) and its share of the sparse matrix, twice (12 each).
  static constexpr std::size_t kBytesPerEntry = std::size_t{32} + 16 + std::size_t{2} * 12;
  /// A reward rule and its index.
  static constexpr std::size_t kBytesPerRewardRule = 128;

  /// `file` is only used to name places in diagnostics.
  /// Throws InputError at `where` when the dimensions are too large to index or to hold within
  /// `limits`.
  ModelBuilder(std::string file,
               std::vector<AgentSpec> agents,
               std::vector<std::string> states,
               SourceLocation where = {},
               ModelLimits limits = {});

  void set_discount(double discount) { discount_ = discount; }
  void set_values(ValueSense values) { values_ = values; }
  /// Where errors about something missing (a row never given) point: usually the end of input.
  void set_end_location(SourceLocation where) { end_where_ = where; }
  /// Start distribution; default (never set) is uniform. Checked to sum to 1 at build().
  void set_start(Eigen::VectorXd start, SourceLocation where);

  /// T(q, a, q') = p. Any index may be kAny. Throws InputError (at `where`) on a bad index
  /// or when the expansion would pass kMaxEntries or the memory limit; probabilities outside
  /// [0,1] are rejected.
  void set_transition(
      std::size_t ja, std::size_t q, std::size_t q2, double p, SourceLocation where);
  /// O(q', a, z) = p over joint observations.
  void set_observation(
      std::size_t ja, std::size_t q2, std::size_t jz, double p, SourceLocation where);
  /// R(q, a, q', z) = value (file's own sign).
  void set_reward(std::size_t ja,
                  std::size_t q,
                  std::size_t q2,
                  std::size_t jz,
                  double value,
                  SourceLocation where);

  std::size_t num_states() const { return states_.size(); }
  std::size_t num_joint_actions() const { return joint_actions_.size(); }
  std::size_t num_joint_observations() const { return joint_observations_.size(); }
  const JointSpace& joint_actions() const { return joint_actions_; }
  const JointSpace& joint_observations() const { return joint_observations_; }
  const std::string& file() const { return file_; }
  const ModelLimits& limits() const { return limits_; }
  /// What the builder has charged against the memory limit so far.
  std::size_t bytes() const { return bytes_; }

  /// Resolves overwrites, checks every T and O row and the start vector sum to 1 within
  /// kRowTolerance (the error names the earliest line that wrote a bad row), reduces R to R(q,a).
  Mpomdp build() &&;

 private:
  struct Entry {
    std::uint64_t key;  // flattened (ja, row, column)
    std::uint32_t seq;  // order written; the highest wins
    double value;
    SourceLocation where;
  };
  struct RewardRule {
    std::size_t ja, q, q2, jz;  // kAny allowed
    double value;
    std::uint32_t seq;
  };

  void expand(std::vector<Entry>& into,
              std::size_t ja,
              std::size_t row,
              std::size_t col,
              std::size_t rows,
              std::size_t cols,
              double value,
              SourceLocation where);
  void check_index(std::size_t index,
                   std::size_t size,
                   const char* what,
                   SourceLocation where) const;
  void check_probability(double p, SourceLocation where) const;
  /// Charges `bytes` more against the limit, or throws at `where` naming it.
  void charge(std::size_t bytes, SourceLocation where, const char* what);
  /// Makes room for `count` more entries without letting capacity pass what the limit allows.
  void reserve_entries(std::vector<Entry>& into, std::size_t count);

  std::string file_;
  std::vector<AgentSpec> agents_;
  std::vector<std::string> states_;
  JointSpace joint_actions_;
  JointSpace joint_observations_;
  double discount_ = 1.0;
  ValueSense values_ = ValueSense::kReward;
  Eigen::VectorXd start_;
  SourceLocation start_where_;
  SourceLocation end_where_;
  bool has_start_ = false;
  std::vector<Entry> transition_entries_;
  std::vector<Entry> observation_entries_;
  std::vector<RewardRule> reward_rules_;
  std::uint32_t seq_ = 0;
  ModelLimits limits_;
  std::size_t bytes_ = 0;
};

}  // namespace beliefguard
