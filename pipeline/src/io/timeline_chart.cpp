#include "divnav/io/timeline_chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace divnav::io {

namespace {

cv::Scalar bgr(const std::array<std::uint8_t, 3>& c) { return cv::Scalar(c[0], c[1], c[2]); }

std::string ms(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v >= 100 ? "%.0f" : "%.1f", v);
  return buf;
}

}  // namespace

int TimelineChartGeometry::xOf(double t_ms) const noexcept {
  const double f = (t_ms - t0_ms) / (t1_ms - t0_ms);
  return kLabelWidth + static_cast<int>(std::lround(f * plotWidth()));
}

TimelineChartGeometry TimelineChartGeometry::layout(const std::vector<TimelineSpan>& spans,
                                                    const std::vector<TimelineMark>& marks,
                                                    int width_px) {
  TimelineChartGeometry g;
  g.width_px = width_px;
  double lo = 0.0, hi = 0.0;
  for (const auto& s : spans) {
    lo = std::min(lo, s.start_ms);
    hi = std::max(hi, s.end_ms);
  }
  for (const auto& m : marks) {
    lo = std::min(lo, m.at_ms);
    hi = std::max(hi, m.at_ms);
  }
  if (hi <= lo) hi = lo + 1.0;
  const double pad = 0.05 * (hi - lo);
  g.t0_ms = lo - (lo < 0.0 ? pad : 0.0);
  g.t1_ms = hi + pad;
  return g;
}

Status writeTimelineChart(const std::string& path, const std::string& title,
                          const std::vector<TimelineSpan>& spans,
                          const std::vector<TimelineMark>& marks, int width_px) {
  if (spans.empty()) return {ErrorCode::kInvalidArgument, "timeline chart: no spans"};
  if (width_px < 300) return {ErrorCode::kInvalidArgument, "timeline chart: width under 300 px"};
  for (const auto& s : spans) {
    if (!std::isfinite(s.start_ms) || !std::isfinite(s.end_ms) || s.end_ms < s.start_ms) {
      return {ErrorCode::kInvalidArgument,
              "timeline chart: span '" + s.label + "' is not a finite interval"};
    }
  }
  for (const auto& m : marks) {
    if (!std::isfinite(m.at_ms)) {
      return {ErrorCode::kInvalidArgument, "timeline chart: mark '" + m.label + "' not finite"};
    }
  }
  using G = TimelineChartGeometry;
  const G g = G::layout(spans, marks, width_px);
  const int rows = static_cast<int>(spans.size());
  const int height = G::kTopMargin + rows * G::kRowHeight + G::kBottomMargin;
  cv::Mat image(height, width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(image, title, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  const int plot_bottom = G::kTopMargin + rows * G::kRowHeight;
  // The time axis, with ticks at round numbers of milliseconds.
  cv::line(image, cv::Point(G::kLabelWidth, plot_bottom), cv::Point(g.xOf(g.t1_ms), plot_bottom),
           cv::Scalar(0, 0, 0));
  const double span = g.t1_ms - g.t0_ms;
  double step = std::pow(10.0, std::floor(std::log10(span / 5.0)));
  if (span / step > 10) step *= 2;
  if (span / step > 10) step *= 2.5;
  for (double t = std::ceil(g.t0_ms / step) * step; t <= g.t1_ms; t += step) {
    const int x = g.xOf(t);
    cv::line(image, cv::Point(x, plot_bottom), cv::Point(x, plot_bottom + 4), cv::Scalar(0, 0, 0));
    cv::putText(image, ms(t), cv::Point(x - 8, plot_bottom + 16), cv::FONT_HERSHEY_PLAIN, 0.9,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(image, "ms from the frame's stamp", cv::Point(G::kLabelWidth, plot_bottom + 32),
              cv::FONT_HERSHEY_PLAIN, 0.9, cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  for (int i = 0; i < rows; ++i) {
    const TimelineSpan& s = spans[static_cast<std::size_t>(i)];
    const int top = G::kTopMargin + i * G::kRowHeight;
    cv::putText(image, s.label, cv::Point(8, top + G::kRowHeight / 2 + 5), cv::FONT_HERSHEY_PLAIN,
                1.0, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const int x0 = g.xOf(s.start_ms);
    const int x1 = std::max(x0 + 1, g.xOf(s.end_ms));
    cv::rectangle(image, cv::Point(x0, top + G::kBarInset),
                  cv::Point(x1 - 1, top + G::kRowHeight - G::kBarInset - 1), bgr(G::kBarColour),
                  cv::FILLED);
    cv::putText(image, ms(s.end_ms - s.start_ms) + " ms", cv::Point(x1 + 4, top + 18),
                cv::FONT_HERSHEY_PLAIN, 0.85, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const TimelineMark& m = marks[i];
    const int x = g.xOf(m.at_ms);
    cv::line(image, cv::Point(x, G::kTopMargin), cv::Point(x, plot_bottom - 1), bgr(G::kMarkColour),
             1);
    // The label right of its line, or left of it where it would leave the image.
    const std::string text = m.label + " " + ms(m.at_ms);
    int base = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_PLAIN, 0.85, 1, &base);
    const int tx = x + 3 + size.width < width_px ? x + 3 : x - 3 - size.width;
    // One line per mark (the first lowest), so that near marks do not write over each other.
    const int ty = G::kTopMargin - 6 - 12 * static_cast<int>(i % 2);
    cv::putText(image, text, cv::Point(tx, ty), cv::FONT_HERSHEY_PLAIN, 0.85, bgr(G::kMarkColour),
                1, cv::LINE_AA);
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) return {ErrorCode::kIo, "cannot write " + path + " (imwrite failed)"};
  return Status::ok();
}

}  // namespace divnav::io
