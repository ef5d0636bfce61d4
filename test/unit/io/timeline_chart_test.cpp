// The Gantt chart of one frame (io/timeline_chart.hpp): each bar covers exactly the columns its
// span maps to on the shared axis, marks are where their time maps to, bad input writes nothing.
#include "divnav/io/timeline_chart.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

namespace divnav::io {
namespace {

namespace fs = std::filesystem;
using G = TimelineChartGeometry;

bool isBar(const cv::Vec3b& p) {
  return p[0] == G::kBarColour[0] && p[1] == G::kBarColour[1] && p[2] == G::kBarColour[2];
}

TEST(TimelineChart, BarsAndMarksSitWhereTheirTimesMapTo) {
  const std::vector<TimelineSpan> spans = {
      {"integrate", 0.0, 12.0}, {"update", 12.5, 14.0}, {"query", 14.0, 15.0}};
  const std::vector<TimelineMark> marks = {{"S_comb", 15.5}, {"candidates", 18.0}};
  const fs::path path =
      fs::temp_directory_path() / ("divnav_gantt_" + std::to_string(getpid()) + ".png");
  ASSERT_TRUE(writeTimelineChart(path.string(), "frame 8", spans, marks, 900));
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 900);
  EXPECT_EQ(image.rows, G::kTopMargin + 3 * G::kRowHeight + G::kBottomMargin);
  // The axis: [0, 18 + 5 %].
  const G g = G::layout(spans, marks, 900);
  EXPECT_DOUBLE_EQ(g.t0_ms, 0.0);
  EXPECT_DOUBLE_EQ(g.t1_ms, 18.0 * 1.05);
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const int y = G::kTopMargin + static_cast<int>(i) * G::kRowHeight + G::kRowHeight / 2;
    const int x0 = g.xOf(spans[i].start_ms);
    const int x1 = g.xOf(spans[i].end_ms);
    EXPECT_TRUE(isBar(image.at<cv::Vec3b>(y, x0))) << spans[i].label;
    EXPECT_TRUE(isBar(image.at<cv::Vec3b>(y, x1 - 1))) << spans[i].label;
    EXPECT_FALSE(isBar(image.at<cv::Vec3b>(y, x0 - 1))) << spans[i].label;
    EXPECT_FALSE(isBar(image.at<cv::Vec3b>(y, x1))) << spans[i].label;
    // No other row's bar colour in the row's own label column.
    EXPECT_FALSE(isBar(image.at<cv::Vec3b>(y, G::kLabelWidth / 2)));
  }
  // integrate covers 12 of the 18.9 ms axis: 12 / 18.9 of the plot width.
  EXPECT_EQ(g.xOf(12.0) - g.xOf(0.0), static_cast<int>(std::lround(12.0 / 18.9 * g.plotWidth())));
  const int mark_x = g.xOf(18.0);
  const cv::Vec3b m = image.at<cv::Vec3b>(G::kTopMargin + 2, mark_x);
  EXPECT_EQ(m[2], G::kMarkColour[2]);
  fs::remove(path);
}

TEST(TimelineChart, BadInputWritesNothing) {
  const fs::path path =
      fs::temp_directory_path() / ("divnav_gantt_bad_" + std::to_string(getpid()) + ".png");
  EXPECT_FALSE(writeTimelineChart(path.string(), "t", {}, {}));
  EXPECT_FALSE(writeTimelineChart(path.string(), "t", {{"a", 2.0, 1.0}}, {}));
  EXPECT_FALSE(writeTimelineChart(path.string(), "t", {{"a", 0.0, NAN}}, {}));
  EXPECT_FALSE(writeTimelineChart(path.string(), "t", {{"a", 0.0, 1.0}}, {{"m", INFINITY}}));
  EXPECT_FALSE(writeTimelineChart(path.string(), "t", {{"a", 0.0, 1.0}}, {}, 100));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(writeTimelineChart("/nonexistent-dir/x.png", "t", {{"a", 0.0, 1.0}}, {}));
}

}  // namespace
}  // namespace divnav::io
