#pragma once
// Hand-made grids for the navigation tests, drawn as text. Row r of the text is iy = r, column c
// is ix = c. Legend:
//   '.' unobserved, navigable          'o' observed, not explored (O - E), navigable
//   'E' explored, navigable            'C' explored and checked (searched), navigable
//   '#' occupied: observed + explored, not navigable
//   '%' occupied: observed, not explored, not navigable

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "divnav/map/exploration_layers.hpp"
#include "divnav/map/grid_geometry.hpp"

namespace divnav::nav::testing {

struct TestMap {
  GridGeometry grid;
  ExplorationLayers layers;
  std::vector<float> s_comb;
  void setS(int ix, int iy, float s) {
    s_comb[static_cast<std::size_t>(iy) * grid.size_x + ix] = s;
  }
  float s(int ix, int iy) const { return s_comb[static_cast<std::size_t>(iy) * grid.size_x + ix]; }
};

inline TestMap blankMap(int size_x, int size_y, double cell_size_m = 0.1) {
  TestMap m;
  m.grid.size_x = size_x;
  m.grid.size_y = size_y;
  m.grid.cell_size_m = cell_size_m;
  const auto n = static_cast<std::size_t>(size_x) * size_y;
  m.layers.size_x = size_x;
  m.layers.size_y = size_y;
  for (auto* l : {&m.layers.observed, &m.layers.explored, &m.layers.checked, &m.layers.occupied}) {
    l->assign(n, 0);
  }
  m.layers.navigable.assign(n, 1);
  m.s_comb.assign(n, 0.0f);
  return m;
}

inline void setCell(TestMap& m, int ix, int iy, char c) {
  const auto i = static_cast<std::size_t>(iy) * m.grid.size_x + ix;
  auto& L = m.layers;
  L.observed[i] = L.explored[i] = L.checked[i] = L.occupied[i] = 0;
  L.navigable[i] = 1;
  switch (c) {
    case '.':
      break;
    case 'o':
      L.observed[i] = 1;
      break;
    case 'E':
      L.observed[i] = L.explored[i] = 1;
      break;
    case 'C':
      L.observed[i] = L.explored[i] = L.checked[i] = 1;
      break;
    case '#':
      L.observed[i] = L.explored[i] = L.occupied[i] = 1;
      L.navigable[i] = 0;
      break;
    case '%':
      L.observed[i] = L.occupied[i] = 1;
      L.navigable[i] = 0;
      break;
    default:
      ADD_FAILURE() << "unknown map character '" << c << "'";
  }
}

inline TestMap mapFromText(const std::vector<std::string>& rows, double cell_size_m = 0.1) {
  TestMap m =
      blankMap(static_cast<int>(rows.at(0).size()), static_cast<int>(rows.size()), cell_size_m);
  for (int iy = 0; iy < m.grid.size_y; ++iy) {
    EXPECT_EQ(rows[iy].size(), rows[0].size()) << "ragged map row " << iy;
    for (int ix = 0; ix < m.grid.size_x; ++ix) setCell(m, ix, iy, rows[iy][ix]);
  }
  return m;
}

/// Fills the rectangle [x0, x1] x [y0, y1] (inclusive) with one character.
inline void fillRect(TestMap& m, int x0, int y0, int x1, int y1, char c) {
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) setCell(m, ix, iy, c);
}

}  // namespace divnav::nav::testing
