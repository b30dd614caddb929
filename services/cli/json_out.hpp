// The commands' --json output: values built with nlohmann::ordered_json and printed by
// services::json_line (json_text.hpp), one object per line.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "json_text.hpp"

namespace beliefguard::cli {

using nlohmann::ordered_json;

/// A vector as a JSON array of numbers.
inline ordered_json json_array(const Eigen::Ref<const Eigen::VectorXd>& v) {
  ordered_json out = ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

}  // namespace beliefguard::cli
