#include "beliefguard/model/joint_space.hpp"

#include <cassert>

namespace beliefguard {

JointSpace::JointSpace(std::vector<std::size_t> radices) : radices_(std::move(radices)) {
  strides_.assign(radices_.size(), 1);
  size_ = 1;
  for (std::size_t i = radices_.size(); i-- > 0;) {
    assert(radices_[i] >= 1);
    strides_[i] = size_;
    size_ *= radices_[i];
  }
}

std::size_t JointSpace::compose(std::span<const std::size_t> parts) const {
  assert(parts.size() == radices_.size());
  std::size_t joint = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    assert(parts[i] < radices_[i]);
    joint += parts[i] * strides_[i];
  }
  return joint;
}

std::vector<std::size_t> JointSpace::decompose(std::size_t joint) const {
  assert(joint < size_);
  std::vector<std::size_t> parts(radices_.size());
  for (std::size_t i = 0; i < radices_.size(); ++i) parts[i] = (joint / strides_[i]) % radices_[i];
  return parts;
}

std::size_t JointSpace::component(std::size_t joint, std::size_t agent) const {
  assert(agent < radices_.size() && joint < size_);
  return (joint / strides_[agent]) % radices_[agent];
}

}  // namespace beliefguard
