// Mixed-radix indexing of joint actions and joint observations (first agent most significant,
// MADP's convention): ja = ((a_0·|A_1| + a_1)·|A_2| + a_2)…
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace beliefguard {

class JointSpace {
 public:
  JointSpace() = default;
  /// radices[i] = number of choices of agent i; each must be ≥ 1.
  explicit JointSpace(std::vector<std::size_t> radices);

  std::size_t size() const { return size_; }
  std::size_t num_agents() const { return radices_.size(); }
  std::size_t radix(std::size_t agent) const { return radices_[agent]; }

  /// Joint index of one choice per agent; asserts each part < its radix.
  std::size_t compose(std::span<const std::size_t> parts) const;
  /// The per-agent parts of a joint index.
  std::vector<std::size_t> decompose(std::size_t joint) const;
  /// Agent `agent`'s part of a joint index.
  std::size_t component(std::size_t joint, std::size_t agent) const;

 private:
  std::vector<std::size_t> radices_;
  std::vector<std::size_t> strides_;  // strides_[i] = Π_{j>i} radices_[j]
  std::size_t size_ = 1;
};

}  // namespace beliefguard
