#pragma once
/// @file detector_test_support.hpp
/// What the YOLO tests (decode, OpenCV DNN, TorchScript detectors) share: decode configs, a fresh
/// folder per test for the models and cards they write, the detector's letterboxed input, the heads
/// of a kernel = stride Conv computed in plain loops and arranged as the reference's logical
/// tensors (yolo_reference.hpp), and the comparison of detections with the reference's boxes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "divnav/models/image_preprocess.hpp"
#include "divnav/models/yolo_decode.hpp"
#include "divnav/perception/detector.hpp"
#include "yolo_reference.hpp"

namespace divnav::models::detector_test {

/// A decode config with the fields every test sets; the others keep their defaults.
inline YoloDecodeConfig yoloConfig(YoloHead head, int num_classes, int input_width_px,
                                   int input_height_px, std::vector<int> strides,
                                   float score_threshold, float nms_iou) {
  YoloDecodeConfig c;
  c.head = head;
  c.num_classes = num_classes;
  c.input_width_px = input_width_px;
  c.input_height_px = input_height_px;
  c.strides = std::move(strides);
  c.score_threshold = score_threshold;
  c.nms_iou = nms_iou;
  return c;
}

/// A fixture that owns `dir_`, made fresh by makeDir for the test and removed after it.
class DetectorTestDir : public ::testing::Test {
 protected:
  /// Per process and test: parallel ctest runs (and build folders) never share a folder.
  void makeDir(const std::string& prefix) {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  /// Writes `text` to the file `name` in the folder; its path.
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

/// The detector's input for `rgb` (w x h) letterboxed into size x size, as preprocessImage makes
/// it (tested in image_preprocess_test).
inline std::vector<float> letterboxInput(const std::vector<std::uint8_t>& rgb, int w, int h,
                                         int size) {
  ImagePreprocessing p;
  p.input_width_px = p.input_height_px = size;
  p.resize = ResizeMode::kLetterbox;
  std::vector<float> chw;
  EXPECT_TRUE(preprocessImage({rgb.data(), w, h}, p, chw).isOk());
  return chw;
}

/// One Conv's output: [channel][y][x].
using ConvOutput = std::vector<std::vector<std::vector<double>>>;

/// A Conv (kernel = stride = s, 3 -> channels, weight(o, i, ky, kx), bias(o)) on the
/// 1 x 3 x size x size input `chw`, in loops.
template <class Weight, class Bias>
ConvOutput conv(const std::vector<float>& chw, int size, int s, int channels, Weight weight,
                Bias bias) {
  const int g = size / s;
  ConvOutput out(channels, std::vector<std::vector<double>>(g, std::vector<double>(g)));
  for (int o = 0; o < channels; ++o)
    for (int y = 0; y < g; ++y)
      for (int x = 0; x < g; ++x) {
        double acc = bias(o);
        for (int i = 0; i < 3; ++i)
          for (int ky = 0; ky < s; ++ky)
            for (int kx = 0; kx < s; ++kx)
              acc += double(weight(o, i, ky, kx)) *
                     chw[(static_cast<std::size_t>(i) * size + y * s + ky) * size + x * s + kx];
        out[o][y][x] = acc;
      }
  return out;
}

/// A YOLOv8 level's head appended to logical[a][c] (anchors row-major over the grid).
inline void appendV8Level(const ConvOutput& h, std::vector<std::vector<double>>& logical) {
  for (std::size_t y = 0; y < h[0].size(); ++y)
    for (std::size_t x = 0; x < h[0][0].size(); ++x) {
      std::vector<double> a(h.size());
      for (std::size_t c = 0; c < h.size(); ++c) a[c] = h[c][y][x];
      logical.push_back(a);
    }
}

/// A YOLOv7 level's head (channels first: anchor-major, `fields` per anchor) as
/// [anchor][y][x][field], each value through `f`.
template <class F>
std::vector<std::vector<std::vector<std::vector<double>>>> v7Level(const ConvOutput& h, int anchors,
                                                                   int fields, F f) {
  const std::size_t gh = h[0].size(), gw = h[0][0].size();
  std::vector<std::vector<std::vector<std::vector<double>>>> level(
      anchors, std::vector<std::vector<std::vector<double>>>(
                   gh, std::vector<std::vector<double>>(gw, std::vector<double>(fields))));
  for (int a = 0; a < anchors; ++a)
    for (std::size_t y = 0; y < gh; ++y)
      for (std::size_t x = 0; x < gw; ++x)
        for (int k = 0; k < fields; ++k) level[a][y][x][k] = f(h[a * fields + k][y][x]);
  return level;
}

/// The detections against the reference's boxes, in order: label (labels[cls]), score, and the
/// pixel box = floor / ceil of the reference corners, within a float rounding of an integer.
inline void expectDetections(const std::vector<Detection>& got,
                             const std::vector<yolo_reference::RefBox>& want,
                             const std::vector<std::string>& labels) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("detection " + std::to_string(i));
    EXPECT_EQ(got[i].label, labels[static_cast<std::size_t>(want[i].cls)]);
    EXPECT_NEAR(got[i].score, want[i].score, 2e-5);
    EXPECT_NEAR(got[i].box.x_min_px, std::floor(want[i].x0), 1.0);
    EXPECT_NEAR(got[i].box.y_min_px, std::floor(want[i].y0), 1.0);
    EXPECT_NEAR(got[i].box.x_max_px, std::ceil(want[i].x1), 1.0);
    EXPECT_NEAR(got[i].box.y_max_px, std::ceil(want[i].y1), 1.0);
  }
}

}  // namespace divnav::models::detector_test
