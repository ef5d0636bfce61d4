#pragma once
/// @file yolo_detector_base.hpp
/// What the OpenCV DNN and the TorchScript YOLO detectors share: their config (from the model
/// card) and the frame flow around the backend's forward pass.

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/models/image_preprocess.hpp"
#include "divnav/models/yolo_classes.hpp"
#include "divnav/models/yolo_decode.hpp"
#include "divnav/perception/detector.hpp"

namespace divnav::models {

/// What a YOLO raw-head detector is built from (the loader fills it from the model card).
struct YoloDetectorConfig {
  std::string where;                 ///< Error message prefix ("model card /m/yolo.yaml").
  std::string model_path;            ///< The model file (ONNX or TorchScript).
  ImagePreprocessing preprocessing;  ///< Letterbox for YOLO; its input size is decode's.
  YoloDecodeConfig decode;
  std::vector<std::string> class_names;   ///< decode.num_classes names.
  std::vector<std::string> output_names;  ///< OpenCV: the graph outputs, in stride order.
  std::string method = "forward";         ///< TorchScript: the method to call.
  int threads = 0;  ///< Backend intra-op threads, set at create (process-wide); 0 = unchanged.
};

/// The frame flow both YOLO detectors share: asked texts -> known classes, preprocessing, the
/// backend's forward (runModel), decode + NMS, Detection (label = the asked text, score, pixel
/// box, instance_id 0). Asked texts the model does not know are logged once and counted; when
/// none of the asked texts is known, the model is not run. A frame the model fails on or whose
/// outputs are wrong (shape, NaN) is rejected with its Status and counted; `out` is then empty.
/// NOT thread safe.
class YoloDetectorBase : public Detector {
 public:
  Status detect(const EncoderInput& input, const std::vector<std::string>& classes,
                std::vector<Detection>& out) final;

  const YoloDetectorConfig& config() const noexcept { return config_; }
  /// Frames the model ran on successfully.
  std::uint64_t framesDetected() const noexcept { return frames_detected_; }
  /// Frames rejected with an error (bad input, backend failure, wrong or non-finite outputs).
  std::uint64_t framesRejected() const noexcept { return frames_rejected_; }
  /// Asked texts the model does not know, summed over frames.
  std::uint64_t unknownClassRequests() const noexcept { return unknown_class_requests_; }

 protected:
  YoloDetectorBase(YoloDetectorConfig config, YoloDecoder decoder);
  /// Runs the model on `chw` (1 x 3 x H x W); points `outputs` at its output tensors (valid until
  /// the next call). Never throws.
  virtual Status runModel(std::vector<float>& chw, std::vector<YoloTensorView>& outputs) = 0;
  /// For create(): one forward on a padding-only input; checks the number and shapes of the
  /// outputs against the card (kSizeMismatch naming the card and the output).
  Status checkModelOutputs();

 private:
  YoloDetectorConfig config_;
  YoloDecoder decoder_;
  YoloClassMatcher matcher_;
  std::vector<float> chw_;
  std::vector<YoloTensorView> outputs_;
  std::vector<YoloBox> boxes_;
  std::uint64_t frames_detected_ = 0;
  std::uint64_t frames_rejected_ = 0;
  std::uint64_t unknown_class_requests_ = 0;
};

}  // namespace divnav::models
