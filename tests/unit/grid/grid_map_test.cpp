// GridMap against hand-worked cases and a naive re-derivation of the motion model: rows sum to 1,
// walls and the border keep the robot in place, neighbours, disks and path lengths.
#include "beliefguard/grid/grid_map.hpp"

#include <gtest/gtest.h>

#include <map>
#include <stdexcept>

namespace beliefguard::grid {
namespace {

// Map from ASCII rows: '#' wall, anything else free.
GridMap make_map(const std::vector<std::string>& rows, double success = 0.9) {
  std::vector<bool> walls;
  for (const std::string& row : rows)
    for (const char ch : row) walls.push_back(ch == '#');
  return GridMap(static_cast<int>(rows[0].size()), static_cast<int>(rows.size()), walls, success);
}

// The model written out directly (docs/design.md §2), for comparison with the precomputed tables.
std::map<Cell, double> naive_motion(const GridMap& map, Cell c, Move m) {
  std::map<Cell, double> out;
  if (m == Move::kStay) return {{c, 1.0}};
  int tx = map.x(c);
  int ty = map.y(c);
  if (m == Move::kNorth) --ty;
  if (m == Move::kSouth) ++ty;
  if (m == Move::kEast) ++tx;
  if (m == Move::kWest) --tx;
  auto free = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < map.width() && y < map.height() && !map.is_wall(map.cell(x, y));
  };
  if (!free(tx, ty)) {
    tx = map.x(c);
    ty = map.y(c);
  }
  out[map.cell(tx, ty)] += map.move_success();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const Cell to = free(tx + dx, ty + dy) ? map.cell(tx + dx, ty + dy) : c;
      out[to] += (1.0 - map.move_success()) / 8.0;
    }
  return out;
}

TEST(GridMap, MotionMatchesTheModelAndRowsSumToOne) {
  const GridMap map = make_map({"..#..", ".#...", ".....", "#..#."});
  for (Cell c = 0; c < map.num_cells(); ++c) {
    if (map.is_wall(c)) continue;
    for (std::size_t mi = 0; mi < kNumMoves; ++mi) {
      const auto m = static_cast<Move>(mi);
      const auto row = map.motion(c, m);
      double sum = 0.0;
      std::map<Cell, double> expected = naive_motion(map, c, m);
      std::size_t nonzero = 0;
      for (const auto& [cell, p] : expected) nonzero += p > 0.0 ? 1 : 0;
      ASSERT_EQ(row.size(), nonzero) << "cell " << c << " move " << to_string(m);
      for (std::size_t j = 0; j < row.size(); ++j) {
        if (j > 0) {
          EXPECT_LT(row[j - 1].cell, row[j].cell);
        }
        EXPECT_FALSE(map.is_wall(row[j].cell));
        EXPECT_NEAR(row[j].p, expected[row[j].cell], 1e-15);
        sum += row[j].p;
      }
      EXPECT_NEAR(sum, 1.0, 1e-15);
    }
  }
}

TEST(GridMap, HandWorkedMoveEastFromTheCentre) {
  const GridMap map = make_map({"...", "...", "..."});
  const auto row = map.motion(map.cell(1, 1), Move::kEast);
  std::map<Cell, double> got;
  for (const auto& e : row) got[e.cell] = e.p;
  EXPECT_DOUBLE_EQ(got[map.cell(2, 1)], 0.9);
  // Three of the 8 cells around (2,1) are off the grid: they keep the robot at (1,1), which is
  // also one of the 8 itself.
  EXPECT_NEAR(got[map.cell(1, 1)], 4 * 0.1 / 8, 1e-15);
  EXPECT_NEAR(got[map.cell(2, 0)], 0.1 / 8, 1e-15);
  EXPECT_EQ(got.count(map.cell(0, 1)), 0u);
}

TEST(GridMap, WallsAndBorderKeepTheRobotInPlace) {
  const GridMap map = make_map({"...", ".#.", "..."}, 1.0);
  EXPECT_EQ(map.target(map.cell(1, 0), Move::kSouth), map.cell(1, 0));  // wall
  EXPECT_EQ(map.target(map.cell(1, 0), Move::kNorth), map.cell(1, 0));  // border
  EXPECT_EQ(map.target(map.cell(0, 0), Move::kWest), map.cell(0, 0));
  EXPECT_EQ(map.target(map.cell(0, 0), Move::kEast), map.cell(1, 0));
  EXPECT_EQ(map.target(map.cell(0, 0), Move::kSouth), map.cell(0, 1));
  const auto blocked = map.motion(map.cell(1, 0), Move::kSouth);
  ASSERT_EQ(blocked.size(), 1u);
  EXPECT_EQ(blocked[0].cell, map.cell(1, 0));
  EXPECT_EQ(blocked[0].p, 1.0);
  const auto stay = map.motion(map.cell(2, 2), Move::kStay);
  ASSERT_EQ(stay.size(), 1u);
  EXPECT_EQ(stay[0].p, 1.0);
}

TEST(GridMap, NeighboursAreTheFreeCellsAround) {
  const GridMap map = make_map({"...", ".#.", "..."});
  const auto corner = map.neighbours(map.cell(0, 0));
  EXPECT_EQ(std::vector<Cell>(corner.begin(), corner.end()),
            (std::vector<Cell>{map.cell(1, 0), map.cell(0, 1)}));
  EXPECT_EQ(map.neighbours(map.cell(1, 0)).size(), 4u);
  const GridMap lonely = make_map({".#", "##"});
  EXPECT_TRUE(lonely.neighbours(0).empty());
}

TEST(GridMap, DiskIsEuclideanFreeAndSorted) {
  const GridMap map = make_map({".....", ".....", "..#..", ".....", "....."});
  const Cell centre = map.cell(2, 1);
  EXPECT_EQ(map.disk(centre, 0.0), (std::vector<Cell>{centre}));
  EXPECT_EQ(map.disk(centre, 1.0), (std::vector<Cell>{map.cell(2, 0), map.cell(1, 1), centre,
                                                      map.cell(3, 1)}));  // (2,2) wall
  EXPECT_EQ(map.disk(centre, 1.5).size(), 8u);
  const auto r2 = map.disk(map.cell(0, 0), 2.0);
  EXPECT_EQ(r2.size(), 6u);  // (0,0) (1,0) (2,0) (0,1) (1,1) (0,2)
  EXPECT_TRUE(std::is_sorted(r2.begin(), r2.end()));
  EXPECT_THROW(map.disk(centre, -1.0), std::invalid_argument);
  EXPECT_THROW(map.disk(99, 1.0), std::invalid_argument);
}

TEST(GridMap, DistancesGoAroundWalls) {
  const GridMap map = make_map({"....", "###.", "...."});
  const auto d = map.distances_from(map.cell(0, 0), [&](Cell c) { return !map.is_wall(c); });
  EXPECT_EQ(d[map.cell(0, 0)], 0);
  EXPECT_EQ(d[map.cell(3, 0)], 3);
  EXPECT_EQ(d[map.cell(0, 2)], 8);
  EXPECT_EQ(d[map.cell(0, 1)], -1);  // wall
  const auto blocked = map.distances_from(
      map.cell(0, 0), [&](Cell c) { return !map.is_wall(c) && c != map.cell(3, 1); });
  EXPECT_EQ(blocked[map.cell(0, 2)], -1);
}

TEST(GridMap, RejectsBadInput) {
  EXPECT_THROW(GridMap(0, 3, {}, 0.9), std::invalid_argument);
  EXPECT_THROW(GridMap(2, 2, {false, false}, 0.9), std::invalid_argument);
  EXPECT_THROW(GridMap(1, 1, {false}, 1.5), std::invalid_argument);
  EXPECT_STREQ(to_string(Move::kWest), "west");
}

}  // namespace
}  // namespace beliefguard::grid
