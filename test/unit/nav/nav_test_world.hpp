#pragma once
// A tiny stand-in for the simulator, for closed-loop tests of the navigation code: a four-room
// 8 x 8 m house (walls, 1 m doors), a disc sensor that marks cells observed within 1.5 m and
// explored and searched within 1.0 m (and copies the true walls into the occupied layer), N =
// occupied dilated by one cell, and the simulator's discrete action model with 1 cm collision
// substeps.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "divnav/nav/path_follower.hpp"
#include "nav_test_grids.hpp"

namespace divnav::nav::testing {

class FakeHouse {
 public:
  static constexpr int kN = 80;  // 8 m at 0.1 m.

  FakeHouse() : map(blankMap(kN, kN)), wall_(kN * kN, 0) {
    for (int t = 0; t < kN; ++t) {
      wall_[t] = wall_[(kN - 1) * kN + t] = wall_[t * kN] = wall_[t * kN + kN - 1] = 1;
      if (!(t >= 15 && t < 25) && !(t >= 55 && t < 65)) {
        wall_[40 * kN + t] = 1;
        wall_[t * kN + 40] = 1;
      }
    }
    pose = {map.grid.centerX(20), map.grid.centerY(20), 0.0};
  }

  bool isWall(int ix, int iy) const { return wall_[iy * kN + ix] != 0; }

  /// Reveals the map around the agent and recomputes N.
  void sense() {
    const GridGeometry& g = map.grid;
    const auto c = g.cellAt(pose.x_m, pose.y_m);
    for (int iy = 0; iy < kN; ++iy)
      for (int ix = 0; ix < kN; ++ix) {
        const double r = std::hypot(ix - c->ix, iy - c->iy) * g.cell_size_m;
        if (r > 1.5) continue;
        const std::size_t i = static_cast<std::size_t>(iy) * kN + ix;
        map.layers.observed[i] = 1;
        if (r <= 1.0) map.layers.explored[i] = map.layers.checked[i] = 1;  // c_chk grows with c.
        map.layers.occupied[i] = wall_[i];
      }
    for (int iy = 0; iy < kN; ++iy)
      for (int ix = 0; ix < kN; ++ix) {
        bool free = true;
        for (int dy = -1; dy <= 1 && free; ++dy)
          for (int dx = -1; dx <= 1 && free; ++dx) {
            const int x = ix + dx, y = iy + dy;
            free = !(x >= 0 && y >= 0 && x < kN && y < kN && map.layers.occupied[y * kN + x]);
          }
        map.layers.navigable[static_cast<std::size_t>(iy) * kN + ix] = free;
      }
  }

  /// A new query: the searched map C is empty again (BeliefMap::resetChecked).
  void resetChecked() { std::fill(map.layers.checked.begin(), map.layers.checked.end(), 0); }

  /// Applies a discrete action: turn 15 deg, or forward 0.25 m stopping before a blocked cell.
  void act(FollowerAction a) {
    constexpr double kTurn = 15.0 * std::numbers::pi / 180.0;
    if (a == FollowerAction::kTurnLeft) pose.yaw_rad += kTurn;
    if (a == FollowerAction::kTurnRight) pose.yaw_rad -= kTurn;
    if (a != FollowerAction::kForward) return;
    for (int k = 0; k < 25; ++k) {
      const double x = pose.x_m + 0.01 * std::cos(pose.yaw_rad);
      const double y = pose.y_m + 0.01 * std::sin(pose.yaw_rad);
      const auto c = map.grid.cellAt(x, y);
      if (!c || blocked(c->ix, c->iy)) break;
      pose.x_m = x;
      pose.y_m = y;
    }
  }

  /// Fraction of the non-wall cells that are explored.
  double exploredFraction() const {
    int free = 0, explored = 0;
    for (int i = 0; i < kN * kN; ++i) {
      if (wall_[i]) continue;
      ++free;
      explored += map.layers.explored[i];
    }
    return static_cast<double>(explored) / free;
  }

  TestMap map;
  Pose2D pose;

 private:
  bool blocked(int ix, int iy) const {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = ix + dx, y = iy + dy;
        if (x < 0 || y < 0 || x >= kN || y >= kN || wall_[y * kN + x]) return true;
      }
    return false;
  }

  std::vector<std::uint8_t> wall_;
};

}  // namespace divnav::nav::testing
