#pragma once
/// @file timeline_chart.hpp
/// A Gantt chart of where one frame's time went (`divnav bench latency --gantt`): one row per
/// span (a stage's tick that carried the frame), a bar from its start to its end on a shared
/// time axis in milliseconds from the frame's stamp, and vertical marks for events (S_comb back,
/// candidates back), written as a PNG.
///
/// Layout (pixels): a `kLabelWidth` column of row labels, then the plot: x = kLabelWidth +
/// round((t_ms - t0) / (t1 - t0) * plot_width), with [t0, t1] = [min(0, starts), the largest end
/// or mark] padded by 5 %; rows kRowHeight high under a kTopMargin title band, bars in kBarColour
/// (BGR) with kBarInset pixels above and below; marks are 1-pixel lines in kMarkColour.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::io {

struct TimelineSpan {
  std::string label;
  double start_ms = 0.0;
  double end_ms = 0.0;
};

struct TimelineMark {
  std::string label;
  double at_ms = 0.0;
};

struct TimelineChartGeometry {
  static constexpr int kLabelWidth = 130;
  static constexpr int kRowHeight = 28;
  static constexpr int kTopMargin = 50;  ///< the title, then the marks' labels
  static constexpr int kBottomMargin = 40;
  static constexpr int kBarInset = 6;
  static constexpr std::array<std::uint8_t, 3> kBarColour{200, 120, 40};  ///< BGR
  static constexpr std::array<std::uint8_t, 3> kMarkColour{30, 30, 220};  ///< BGR
  int width_px = 900;
  double t0_ms = 0.0, t1_ms = 1.0;  ///< set by layout()
  int plotWidth() const noexcept { return width_px - kLabelWidth - 20; }
  /// The image column of time t.
  int xOf(double t_ms) const noexcept;
  /// The axis range for these spans and marks (see the file comment).
  static TimelineChartGeometry layout(const std::vector<TimelineSpan>& spans,
                                      const std::vector<TimelineMark>& marks, int width_px);
};

/// Writes the chart. kInvalidArgument (nothing written) for no spans, a non-finite time, an end
/// before its start or a width under 300 px; kIo if the file cannot be written.
Status writeTimelineChart(const std::string& path, const std::string& title,
                          const std::vector<TimelineSpan>& spans,
                          const std::vector<TimelineMark>& marks, int width_px = 900);

}  // namespace divnav::io
