// What the YAML readers (safety specs, scenarios) share: one bounded document per file, errors at
// FILE:LINE:COL of a node, mappings read in file order with duplicate keys and missing values
// rejected, strict scalars, and a budget of nodes visited so that aliases cannot multiply the work.
#pragma once

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstddef>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "beliefguard/io/text_file.hpp"
#include "beliefguard/model/diagnostic.hpp"

namespace beliefguard::config {

/// A spec or scenario file larger than this is refused before it is parsed (the largest shipped,
/// fireFighting_2_4_3-safety.yaml, is 14 KB).
inline constexpr std::size_t kMaxYamlBytes = std::size_t{8} << 20;
/// Nodes a reader may visit in one file, an alias counted at every use: a 700-byte "billion
/// laughs" of nested aliases would otherwise be read as 10^9 nodes (docs/limits.md).
inline constexpr std::size_t kMaxYamlNodes = 200'000;

/// Counts the documents of a YAML stream and where each starts, nothing else.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;

  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&,
                const std::string&,
                YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&,
                       const std::string&,
                       YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&,
                  const std::string&,
                  YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

inline SourceLocation location_of(const YAML::Mark& m) {
  return m.line >= 0 && m.column >= 0 ? SourceLocation{m.line + 1, m.column + 1} : SourceLocation{};
}

/// The one document of `text`. Throws InputError at FILE:LINE:COL for malformed YAML and for a
/// second document (`---`), which yaml-cpp's Load would silently drop. yaml-cpp's LoadAll is not
/// used: on some malformed input (fuzz/README.md) it yields the same document forever.
inline YAML::Node load_one_document(const std::string& text,
                                    const std::string& file,
                                    const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts documents;
    // Two documents are enough to know: a third call could be yaml-cpp's endless repetition.
    for (int i = 0; i < 2 && parser.HandleNextDocument(documents); ++i) {
    }
    if (documents.starts.size() > 1) {
      const YAML::Mark& first = documents.starts[0];
      const YAML::Mark& second = documents.starts[1];
      if (second.pos <= first.pos)  // the parser did not move: it cannot read past the first
        throw_input_error(file, location_of(second),
                          "malformed YAML: cannot be read as one document");
      throw_input_error(file, location_of(second),
                        "a second YAML document: a " + what + " file holds one (remove the '---')");
    }
  } catch (const YAML::ParserException& e) {
    throw_input_error(file, {e.mark.line + 1, e.mark.column + 1},
                      "malformed YAML: " + excerpt(e.msg, 200));
  } catch (const YAML::Exception& e) {
    throw_input_error(file, {}, "malformed YAML: " + excerpt(e.what(), 200));
  }
  return root;
}

/// A spec or scenario file's text, bounded (kMaxYamlBytes) and checked to be text.
inline std::string read_yaml_file(const std::string& path, const std::string& what) {
  return io::read_text_file(
      path, kMaxYamlBytes, what,
      "the limit of " + std::to_string(kMaxYamlBytes >> 20) + " MB for a " + what + " file");
}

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

  /// Counts `n` nodes visited at `at` against kMaxYamlNodes.
  void visit(const YAML::Node& at, std::size_t n = 1) const {
    nodes_ += n;
    if (nodes_ > kMaxYamlNodes)
      fail(at, "more than " + std::to_string(kMaxYamlNodes) +
                   " YAML nodes read (an alias counts at every use): refused");
  }

  // The map's entries in file order; duplicate keys are errors (yaml-cpp would keep both).
  std::vector<YamlEntry> entries(const YAML::Node& map, const std::string& what) const {
    if (!map.IsMap()) fail(map, what + ": expected a mapping");
    visit(map, 1 + 2 * map.size());
    std::vector<YamlEntry> out;
    std::unordered_map<std::string, std::size_t> seen;  // key → its entry
    for (auto it = map.begin(); it != map.end(); ++it) {
      if (!it->first.IsScalar()) fail(it->first, what + ": expected a plain key");
      const std::string key = it->first.Scalar();
      if (const auto [first, fresh] = seen.emplace(key, out.size()); !fresh)
        fail(it->first, what + ": duplicate key " + quote(key) + " (first at line " +
                            std::to_string(out[first->second].key_node.Mark().line + 1) + ")");
      // A null value would otherwise be reported where the parser noticed it: the next line.
      if (it->second.IsNull()) fail(it->first, excerpt(key) + ": missing value");
      out.push_back(YamlEntry{key, it->first, it->second});
    }
    return out;
  }

  /// The items of a sequence, counted against the node budget.
  std::vector<YAML::Node> items(const YAML::Node& sequence) const {
    visit(sequence, 1 + sequence.size());
    std::vector<YAML::Node> out;
    out.reserve(sequence.size());
    for (const YAML::Node& item : sequence) out.push_back(item);
    return out;
  }

  std::string scalar(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key + ": expected a single value");
    return node.Scalar();
  }

  /// A scalar value as a message shows it (cut, escaped).
  static std::string shown(const YAML::Node& node) { return excerpt(node.Scalar()); }

  double number(const YAML::Node& node, const std::string& key) const {
    const std::string text = scalar(node, key);
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key + ": expected a number, found " + quote(text));
    }
    if (!std::isfinite(value)) fail(node, key + ": expected a finite number, found " + quote(text));
    return value;
  }

  const std::string& file_;

 private:
  mutable std::size_t nodes_ = 0;
};

}  // namespace beliefguard::config
