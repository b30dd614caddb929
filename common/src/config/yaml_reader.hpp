// What the YAML readers (safety specs, scenarios) share: errors at FILE:LINE:COL of a node,
// mappings read in file order with duplicate keys and missing values rejected, strict scalars.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <vector>

#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard::config {

struct YamlEntry {
  std::string key;
  YAML::Node key_node;
  YAML::Node value;
};

class YamlReader {
 protected:
  explicit YamlReader(const std::string& file) : file_(file) {}

  /// Throws InputError at the node's place (yaml-cpp marks are 0-based; unknown → 1:1).
  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const {
    SourceLocation where{1, 1};
    if (at.IsDefined()) {
      const YAML::Mark mark = at.Mark();
      if (mark.line >= 0 && mark.column >= 0) where = {mark.line + 1, mark.column + 1};
    }
    throw_input_error(file_, where, message);
  }

  // The map's entries in file order; duplicate keys are errors (yaml-cpp would keep both).
  std::vector<YamlEntry> entries(const YAML::Node& map, const std::string& what) const {
    if (!map.IsMap()) fail(map, what + ": expected a mapping");
    std::vector<YamlEntry> out;
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, what + ": expected a plain key");
      const std::string key = it->first.Scalar();
      for (const YamlEntry& seen : out)
        if (seen.key == key)
          fail(it->first, what + ": duplicate key '" + key + "' (first at line " +
                              std::to_string(seen.key_node.Mark().line + 1) + ")");
      // A null value would otherwise be reported where the parser noticed it: the next line.
      if (it->second.IsNull()) fail(it->first, key + ": missing value");
      out.push_back(YamlEntry{key, it->first, it->second});
    }
    return out;
  }

  std::string scalar(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key + ": expected a single value");
    return node.Scalar();
  }

  double number(const YAML::Node& node, const std::string& key) const {
    const std::string text = scalar(node, key);
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key + ": expected a number, found '" + text + "'");
    }
    if (!std::isfinite(value)) fail(node, key + ": expected a finite number, found '" + text + "'");
    return value;
  }

  const std::string& file_;
};

}  // namespace beliefguard::config
