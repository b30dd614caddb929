// The case study's world geometry (paper §V): a W×H grid with walls, the five moves, the motion
// model (intended cell w.p. success, else one of the 8 cells around it; walls and the border keep
// the robot in place) and sensor footprints. Precomputed once; every query is a table look-up.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace beliefguard::grid {

/// Row-major cell index: y·width + x, with y = 0 the top row of the map as drawn (north).
using Cell = std::uint32_t;

/// Per-robot actions in this order (joint actions are mixed-radix over robots, first most
/// significant).
enum class Move : std::uint8_t { kStay = 0, kNorth = 1, kSouth = 2, kEast = 3, kWest = 4 };
inline constexpr std::size_t kNumMoves = 5;
const char* to_string(Move m);  // "stay" | "north" | "south" | "east" | "west"

struct CellProbability {
  Cell cell;
  double p;
};

class GridMap {
 public:
  /// `walls` is row-major, width·height entries. Throws std::invalid_argument on bad sizes.
  GridMap(int width, int height, std::vector<bool> walls, double move_success);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t num_cells() const { return walls_.size(); }
  bool is_wall(Cell c) const { return walls_[c]; }
  Cell cell(int x, int y) const { return static_cast<Cell>(y * width_ + x); }
  int x(Cell c) const { return static_cast<int>(c) % width_; }
  int y(Cell c) const { return static_cast<int>(c) / width_; }
  double move_success() const { return move_success_; }

  /// Where `m` aims from `c`: the adjacent cell, or `c` when that is a wall or off the grid.
  Cell target(Cell c, Move m) const {
    assert(c < num_cells());
    return targets_[static_cast<std::size_t>(c) * kNumMoves + static_cast<std::size_t>(m)];
  }
  /// The 8 cells around `c` that are on the grid and not walls (the position sensor's error set).
  std::span<const Cell> neighbours(Cell c) const;
  /// Outcome distribution of `m` from free cell `c` (merged, sorted by cell, sums to 1).
  std::span<const CellProbability> motion(Cell c, Move m) const;
  /// Free cells within Euclidean distance `radius` of `c` (including `c`), sorted.
  std::vector<Cell> disk(Cell c, double radius) const;
  /// Shortest-path lengths (4-connected moves over free cells accepted by `passable`) from `from`;
  /// unreachable cells get -1.
  template <typename Passable>
  std::vector<int> distances_from(Cell from, Passable passable) const;

 private:
  int width_;
  int height_;
  double move_success_;
  Cell aimed_cell(Cell c, Move m) const;  // fills targets_

  std::vector<bool> walls_;
  std::vector<Cell> targets_;  // [cell · kNumMoves + move]: a table, as every query here is
  std::vector<std::uint32_t> neighbour_offsets_;  // CSR into neighbour_cells_
  std::vector<Cell> neighbour_cells_;
  std::vector<std::uint32_t> motion_offsets_;  // CSR over (cell, move)
  std::vector<CellProbability> motion_entries_;
};

template <typename Passable>
std::vector<int> GridMap::distances_from(Cell from, Passable passable) const {
  std::vector<int> dist(num_cells(), -1);
  if (is_wall(from)) return dist;
  std::vector<Cell> queue{from};
  dist[from] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    for (Move m : {Move::kNorth, Move::kSouth, Move::kEast, Move::kWest}) {
      const Cell n = target(c, m);
      if (n == c || dist[n] >= 0 || !passable(n)) continue;
      dist[n] = dist[c] + 1;
      queue.push_back(n);
    }
  }
  return dist;
}

}  // namespace beliefguard::grid
