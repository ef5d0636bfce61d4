#pragma once
/// @file map_window_msg.hpp
/// Dense map values over a rectangle of cells: S_i for every query (query -> blend) or S_comb
/// (blend -> select, mission). Windows keep per-frame traffic to the changed area; a periodic
/// full-map window lets a late or restarted reader catch up.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

struct CellWindow {
  int x_begin = 0;  ///< First column (ix).
  int y_begin = 0;  ///< First row (iy).
  int size_x = 0;
  int size_y = 0;
  int cells() const noexcept { return size_x * size_y; }
};

/// The peak of one similarity map over the whole grid.
struct TextPeak {
  int layer = -1;      ///< Index into the query stage's maps: Q first, then the relation texts.
  float value = 0.0f;  ///< max_c S_layer(c).
  int cell = -1;       ///< Linear index of the first cell with that value (-1: empty map).
};

/// Whether any place of the map meets what the instruction states (issue 17), computed by the
/// query stage over the whole grid with every combined window:
///   S_sat(c) = min over the stated texts t of S_t(c), times the factors of the mapped
///              non-proximity relations as in (R0) of query/relation_operators.hpp,
///   level    = min over the stated texts of max_c S_t(c),
/// the stated texts being the primary and the related texts of its stated proximity relations.
/// Where a place satisfies the instruction, S_sat there comes up to `level`; `level - peak`
/// large means no place seen so far has all of it at once.
struct SatisfactionEvidence {
  /// Peaks one evidence carries at most (the wire's kMaxEvidencePeaks).
  static constexpr std::size_t kMaxPeaks = 32;
  bool valid = false;  ///< Computed: the instruction states at least one constraint.
  float level = 0.0f;
  float peak = 0.0f;  ///< max_c S_sat(c).
  int peak_cell = -1;
  std::vector<TextPeak>
      texts;  ///< The stated texts' peaks, then the relation texts' (<= kMaxPeaks).
};

struct MapWindowMsg {
  MsgHeader header;
  std::uint64_t query_id = 0;
  std::uint64_t map_epoch = 0;
  int grid_size_x = 0;
  int grid_size_y = 0;
  CellWindow window;
  int layers = 1;     ///< Number of maps (S_i: query count; S_comb: 1).
  float alpha = 0.f;  ///< Blend weight (S_comb only).
  bool full = false;  ///< The window is the whole grid (a refresh).
  /// values[(layer * window.size_y + wy) * window.size_x + wx].
  std::vector<float> values;
  /// S_comb windows of a query that states a constraint: the evidence (else valid = false).
  SatisfactionEvidence evidence;

  /// Window inside the grid, values sized, finite (the evidence too, at most kMaxPeaks peaks).
  Status validate() const;
};

/// Copies a window into a dense grid-sized layer set (layers x grid cells).
void applyWindow(const MapWindowMsg& msg, std::vector<float>& dense_layers);
/// The other way: copies window `w` of one dense layer (rows of grid_size_x cells) to `dst`, row
/// by row (w.cells() floats), and returns the end of what it wrote.
float* copyWindowOut(const float* dense_layer, int grid_size_x, const CellWindow& w, float* dst);

}  // namespace divnav::dataflow
