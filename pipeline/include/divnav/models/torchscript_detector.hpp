#pragma once
/// @file torchscript_detector.hpp
/// A YOLO detector on libtorch TorchScript (optional build component, DIVNAV_HAVE_TORCH), for
/// raw-head exports that OpenCV 4.6 DNN cannot run (YOLO-World-like heads with einsum, exports
/// with ops OpenCV lacks; docs/perception.md, "Detectors"). The module's method takes the
/// 1 x 3 x H x W float input and returns the raw head(s) the card describes: one tensor, or a
/// tuple / list of tensors in stride order. Decode and NMS as for OpenCV (yolo_decode.hpp).
///
/// Only declared when the component is built; the loader refuses a TorchScript card otherwise.

#include <memory>

#include "divnav/models/yolo_detector_base.hpp"

namespace divnav::models {

class TorchscriptYoloDetector final : public YoloDetectorBase {
 public:
  /// Loads the module (CPU, eval, no autograd), finds config.method and runs it once on a blank
  /// input to check its outputs. kIo for a missing file, kParse for a file libtorch cannot load
  /// or a missing method, kSizeMismatch for outputs the card does not describe (messages start
  /// with config.where). Never throws.
  static Expected<std::unique_ptr<TorchscriptYoloDetector>> create(
      const YoloDetectorConfig& config);
  ~TorchscriptYoloDetector() override;

 private:
  struct Module;
  TorchscriptYoloDetector(YoloDetectorConfig config, YoloDecoder decoder,
                          std::unique_ptr<Module> module);
  Status runModel(std::vector<float>& chw, std::vector<YoloTensorView>& outputs) override;

  std::unique_ptr<Module> module_;
};

}  // namespace divnav::models
