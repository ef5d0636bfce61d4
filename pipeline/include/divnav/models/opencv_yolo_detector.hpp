#pragma once
/// @file opencv_yolo_detector.hpp
/// A YOLO detector on OpenCV DNN (4.6 on Debian 12; CPU, DNN_BACKEND_OPENCV) for ONNX exports
/// with raw heads: the graph ends before the box decode (YOLOv8: the 1 x (4 reg_max + nc) x A
/// tensor before DFL; YOLOv7: the per-level Conv outputs), which OpenCV 4.6 cannot run
/// (docs/perception.md, "Detectors"); decode and NMS are done in C++ (yolo_decode.hpp).

#include <memory>

#include "divnav/models/yolo_detector_base.hpp"

namespace divnav::models {

class OpenCvYoloDetector final : public YoloDetectorBase {
 public:
  /// Reads the ONNX file, names the outputs config.output_names (one per decode output) and
  /// runs one forward on a blank input to check the outputs' number and shapes. kIo for a
  /// missing file, kParse for a file OpenCV cannot read as ONNX, kInvalidArgument for a bad
  /// config or an unknown output name, kSizeMismatch for outputs the card does not describe
  /// (messages start with config.where). Never throws.
  static Expected<std::unique_ptr<OpenCvYoloDetector>> create(const YoloDetectorConfig& config);
  ~OpenCvYoloDetector() override;

 private:
  struct Net;
  OpenCvYoloDetector(YoloDetectorConfig config, YoloDecoder decoder, std::unique_ptr<Net> net);
  Status runModel(std::vector<float>& chw, std::vector<YoloTensorView>& outputs) override;

  std::unique_ptr<Net> net_;
};

}  // namespace divnav::models
