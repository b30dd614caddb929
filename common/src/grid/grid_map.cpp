// GridMap: validates the map and precomputes, once, the position sensor's neighbour sets and the
// merged outcome list of every (cell, move), so the belief code only ever does table look-ups.
#include "beliefguard/grid/grid_map.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <stdexcept>

namespace beliefguard::grid {

const char* to_string(Move m) {
  switch (m) {
    case Move::kStay:
      return "stay";
    case Move::kNorth:
      return "north";
    case Move::kSouth:
      return "south";
    case Move::kEast:
      return "east";
    case Move::kWest:
      return "west";
  }
  return "?";
}

GridMap::GridMap(int width, int height, std::vector<bool> walls, double move_success)
    : width_(width), height_(height), move_success_(move_success), walls_(std::move(walls)) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("GridMap: width and height must be positive (got " +
                                std::to_string(width) + "x" + std::to_string(height) + ")");
  // Cell is 32-bit; keep w·h (and the CSR offsets) well inside it.
  if (static_cast<long long>(width) * height > (1LL << 28))
    throw std::invalid_argument("GridMap: " + std::to_string(width) + "x" + std::to_string(height) +
                                " is too large");
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (walls_.size() != n)
    throw std::invalid_argument("GridMap: walls has " + std::to_string(walls_.size()) +
                                " entries, expected width*height = " + std::to_string(n));
  if (!(move_success >= 0.0 && move_success <= 1.0))
    throw std::invalid_argument("GridMap: move_success must be in [0, 1] (got " +
                                std::to_string(move_success) + ")");

  // The 8 cells around c that exist; `on_grid` tells which of them are off the map.
  auto ring = [this](Cell c, auto&& visit) {
    const int cx = x(c);
    const int cy = y(c);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = cx + dx;
        const int ny = cy + dy;
        const bool on_grid = nx >= 0 && nx < width_ && ny >= 0 && ny < height_;
        visit(on_grid ? cell(nx, ny) : c, on_grid);
      }
  };

  targets_.reserve(n * kNumMoves);
  for (Cell c = 0; c < n; ++c)
    for (std::size_t m = 0; m < kNumMoves; ++m)
      targets_.push_back(aimed_cell(c, static_cast<Move>(m)));

  neighbour_offsets_.reserve(n + 1);
  neighbour_offsets_.push_back(0);
  for (Cell c = 0; c < n; ++c) {
    ring(c, [&](Cell nb, bool on_grid) {
      if (on_grid && !walls_[nb]) neighbour_cells_.push_back(nb);
    });
    std::sort(neighbour_cells_.begin() + neighbour_offsets_.back(), neighbour_cells_.end());
    neighbour_offsets_.push_back(static_cast<std::uint32_t>(neighbour_cells_.size()));
  }

  // Motion: stay is exact; a move reaches t = target(c, m) w.p. success, else each of the 8 cells
  // around t w.p. (1 − success)/8, and an outcome on a wall or off the grid leaves the robot at c.
  motion_offsets_.reserve(n * kNumMoves + 1);
  motion_offsets_.push_back(0);
  const double slip = (1.0 - move_success_) / 8.0;
  std::map<Cell, double> merged;
  for (Cell c = 0; c < n; ++c) {
    for (std::size_t mi = 0; mi < kNumMoves; ++mi) {
      const auto m = static_cast<Move>(mi);
      merged.clear();
      if (m == Move::kStay || walls_[c]) {
        merged[c] = 1.0;
      } else {
        const Cell t = target(c, m);
        merged[t] += move_success_;
        ring(t, [&](Cell nb, bool on_grid) { merged[on_grid && !walls_[nb] ? nb : c] += slip; });
      }
      for (const auto& [cell_index, p] : merged)
        if (p > 0.0) motion_entries_.push_back({cell_index, p});
      motion_offsets_.push_back(static_cast<std::uint32_t>(motion_entries_.size()));
    }
  }
}

Cell GridMap::aimed_cell(Cell c, Move m) const {
  const int cx = x(c);
  const int cy = y(c);
  int nx = cx;
  int ny = cy;
  switch (m) {
    case Move::kStay:
      return c;
    case Move::kNorth:
      ny = cy - 1;
      break;
    case Move::kSouth:
      ny = cy + 1;
      break;
    case Move::kEast:
      nx = cx + 1;
      break;
    case Move::kWest:
      nx = cx - 1;
      break;
  }
  if (nx < 0 || nx >= width_ || ny < 0 || ny >= height_) return c;
  const Cell t = cell(nx, ny);
  return walls_[t] ? c : t;
}

std::span<const Cell> GridMap::neighbours(Cell c) const {
  assert(c < num_cells());
  return {neighbour_cells_.data() + neighbour_offsets_[c],
          neighbour_offsets_[c + 1] - neighbour_offsets_[c]};
}

std::span<const CellProbability> GridMap::motion(Cell c, Move m) const {
  assert(c < num_cells());
  const std::size_t row = static_cast<std::size_t>(c) * kNumMoves + static_cast<std::size_t>(m);
  return {motion_entries_.data() + motion_offsets_[row],
          motion_offsets_[row + 1] - motion_offsets_[row]};
}

std::vector<Cell> GridMap::disk(Cell c, double radius) const {
  if (c >= num_cells())
    throw std::invalid_argument("GridMap::disk: cell " + std::to_string(c) + " out of range");
  if (!(radius >= 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("GridMap::disk: radius must be finite and >= 0");
  const int reach = static_cast<int>(std::floor(radius));
  const double r2 = radius * radius;
  const int cx = x(c);
  const int cy = y(c);
  std::vector<Cell> out;
  // Row-major scan yields the cells already sorted.
  for (int ny = std::max(0, cy - reach); ny <= std::min(height_ - 1, cy + reach); ++ny)
    for (int nx = std::max(0, cx - reach); nx <= std::min(width_ - 1, cx + reach); ++nx) {
      const int dx = nx - cx;
      const int dy = ny - cy;
      if (static_cast<double>(dx * dx + dy * dy) > r2) continue;
      const Cell d = cell(nx, ny);
      if (!walls_[d]) out.push_back(d);
    }
  return out;
}

}  // namespace beliefguard::grid
