// Barrier trees: linear atoms composed by min / max / negation (paper Proposition 1), evaluated
// either on a flat belief or from atom masses that a model computed its own way.
#include "beliefguard/barrier/barrier.hpp"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace beliefguard {
namespace detail {

struct BarrierNode {
  enum class Kind { kAtom, kAll, kAny, kNot };
  Kind kind = Kind::kAtom;
  BarrierAtom atom;                                          // kAtom only
  std::vector<std::shared_ptr<const BarrierNode>> children;  // kAll/kAny: ≥ 1; kNot: exactly 1
};

// Derived once per tree so that evaluation allocates nothing. Nodes are shared between
// barriers, so a leaf cannot store its own atom index: leaf_atom maps the i-th leaf met
// depth-first to its entry in atoms.
struct BarrierIndex {
  std::vector<BarrierAtom> atoms;
  std::vector<std::size_t> leaf_atom;
  std::size_t min_states = 0;
};

}  // namespace detail

namespace {

using detail::BarrierNode;
using NodePtr = std::shared_ptr<const BarrierNode>;

bool same_atom(const BarrierAtom& x, const BarrierAtom& y) {
  return x.kind == y.kind && x.p == y.p && x.states == y.states;
}

void collect_atoms(const BarrierNode& node, detail::BarrierIndex& index) {
  if (node.kind == BarrierNode::Kind::kAtom) {
    const auto it = std::find_if(index.atoms.begin(), index.atoms.end(),
                                 [&](const BarrierAtom& a) { return same_atom(a, node.atom); });
    index.leaf_atom.push_back(static_cast<std::size_t>(it - index.atoms.begin()));
    if (it == index.atoms.end()) {
      index.atoms.push_back(node.atom);
      if (!node.atom.states.empty())
        index.min_states = std::max(index.min_states, node.atom.states.back() + 1);
    }
    return;
  }
  for (const NodePtr& child : node.children) collect_atoms(*child, index);
}

double compose_node(const BarrierNode& node,
                    std::span<const double> masses,
                    const detail::BarrierIndex& index,
                    std::size_t& leaf) {
  switch (node.kind) {
    case BarrierNode::Kind::kAtom: {
      const std::size_t i = index.leaf_atom[leaf++];
      return index.atoms[i].value(masses[i]);
    }
    case BarrierNode::Kind::kNot:
      return -compose_node(*node.children.front(), masses, index, leaf);
    case BarrierNode::Kind::kAll: {
      double h = std::numeric_limits<double>::infinity();
      for (const NodePtr& child : node.children)
        h = std::min(h, compose_node(*child, masses, index, leaf));
      return h;
    }
    case BarrierNode::Kind::kAny: {
      double h = -std::numeric_limits<double>::infinity();
      for (const NodePtr& child : node.children)
        h = std::max(h, compose_node(*child, masses, index, leaf));
      return h;
    }
  }
  assert(false && "unknown barrier node kind");
  return std::numeric_limits<double>::quiet_NaN();
}

// Shortest text that reads back as the same double, so to_string() never hides a digit of p.
std::string format_number(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

void print_node(const BarrierNode& node, std::string& out) {
  switch (node.kind) {
    case BarrierNode::Kind::kAtom:
      out += node.atom.kind == BarrierAtom::Kind::kAtLeast ? "at_least({" : "at_most({";
      for (std::size_t i = 0; i < node.atom.states.size(); ++i) {
        if (i > 0) out += ',';
        out += std::to_string(node.atom.states[i]);
      }
      out += "}, " + format_number(node.atom.p) + ')';
      return;
    case BarrierNode::Kind::kNot:
      out += "not(";
      print_node(*node.children.front(), out);
      out += ')';
      return;
    case BarrierNode::Kind::kAll:
    case BarrierNode::Kind::kAny:
      out += node.kind == BarrierNode::Kind::kAll ? "all(" : "any(";
      for (std::size_t i = 0; i < node.children.size(); ++i) {
        if (i > 0) out += ", ";
        print_node(*node.children[i], out);
      }
      out += ')';
      return;
  }
}

NodePtr make_atom(BarrierAtom::Kind kind, std::vector<std::size_t> states, double p) {
  // NaN fails both comparisons, so it is rejected too.
  if (!(p >= 0.0 && p <= 1.0))
    throw std::invalid_argument("barrier atom: p must be in [0, 1], got " + format_number(p));
  std::sort(states.begin(), states.end());
  states.erase(std::unique(states.begin(), states.end()), states.end());
  auto node = std::make_shared<BarrierNode>();
  node->kind = BarrierNode::Kind::kAtom;
  node->atom = BarrierAtom{kind, std::move(states), p};
  return node;
}

NodePtr make_composite(BarrierNode::Kind kind, std::vector<NodePtr> children) {
  auto node = std::make_shared<BarrierNode>();
  node->kind = kind;
  node->children = std::move(children);
  return node;
}

}  // namespace

Barrier::Barrier(std::shared_ptr<const detail::BarrierNode> root) : root_(std::move(root)) {
  auto index = std::make_shared<detail::BarrierIndex>();
  collect_atoms(*root_, *index);
  index_ = std::move(index);
}

Barrier Barrier::at_least(std::vector<std::size_t> states, double p) {
  return Barrier(make_atom(BarrierAtom::Kind::kAtLeast, std::move(states), p));
}

Barrier Barrier::at_most(std::vector<std::size_t> states, double p) {
  return Barrier(make_atom(BarrierAtom::Kind::kAtMost, std::move(states), p));
}

Barrier Barrier::all(std::vector<Barrier> parts) {
  if (parts.empty()) throw std::invalid_argument("barrier all(): needs at least one part");
  std::vector<NodePtr> children;
  children.reserve(parts.size());
  for (Barrier& part : parts) children.push_back(std::move(part.root_));
  return Barrier(make_composite(BarrierNode::Kind::kAll, std::move(children)));
}

Barrier Barrier::any(std::vector<Barrier> parts) {
  if (parts.empty()) throw std::invalid_argument("barrier any(): needs at least one part");
  std::vector<NodePtr> children;
  children.reserve(parts.size());
  for (Barrier& part : parts) children.push_back(std::move(part.root_));
  return Barrier(make_composite(BarrierNode::Kind::kAny, std::move(children)));
}

Barrier Barrier::negate(Barrier part) {
  return Barrier(make_composite(BarrierNode::Kind::kNot, {std::move(part.root_)}));
}

double Barrier::evaluate(const Eigen::Ref<const Eigen::VectorXd>& b) const {
  if (static_cast<std::size_t>(b.size()) < index_->min_states)
    throw std::invalid_argument("barrier: belief has " + std::to_string(b.size()) +
                                " states but the barrier uses state " +
                                std::to_string(index_->min_states - 1));
  // Small fixed buffer: real barriers have a handful of atoms; fall back to the heap beyond.
  constexpr std::size_t kInline = 16;
  double inline_masses[kInline] = {};
  std::vector<double> heap_masses;
  const std::size_t n = index_->atoms.size();
  double* masses = inline_masses;
  if (n > kInline) {
    heap_masses.resize(n);
    masses = heap_masses.data();
  }
  for (std::size_t i = 0; i < n; ++i) {
    double mass = 0.0;
    for (const std::size_t q : index_->atoms[i].states) mass += b(static_cast<Eigen::Index>(q));
    masses[i] = mass;
  }
  return compose(std::span<const double>(masses, n));
}

const std::vector<BarrierAtom>& Barrier::atoms() const { return index_->atoms; }

double Barrier::compose(std::span<const double> atom_masses) const {
  assert(atom_masses.size() == index_->atoms.size());
  std::size_t leaf = 0;
  const double h = compose_node(*root_, atom_masses, *index_, leaf);
  assert(leaf == index_->leaf_atom.size());
  return h;
}

std::string Barrier::to_string() const {
  std::string out;
  print_node(*root_, out);
  return out;
}

std::size_t Barrier::min_states() const { return index_->min_states; }

LinearClassK::LinearClassK(double alpha0) : alpha0_(alpha0) {
  if (!(alpha0 > 0.0 && alpha0 < 1.0))
    throw std::invalid_argument("class-K function: alpha0 must be in (0, 1), got " +
                                format_number(alpha0));
}

}  // namespace beliefguard
