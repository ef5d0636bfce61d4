#include "divnav/models/yolo_detector_base.hpp"

#include <algorithm>
#include <string>

namespace divnav::models {

namespace {

Status invalid(const std::string& what) { return {ErrorCode::kInvalidArgument, what}; }

}  // namespace

YoloDetectorBase::YoloDetectorBase(YoloDetectorConfig config, YoloDecoder decoder)
    : config_(std::move(config)), decoder_(std::move(decoder)), matcher_(config_.class_names) {}

Status YoloDetectorBase::checkModelOutputs() {
  const ImagePreprocessing& p = config_.preprocessing;
  const float pad = (static_cast<float>(p.pad_value) * p.scale - p.mean[0]) / p.std[0];
  chw_.assign(3 * static_cast<std::size_t>(p.input_width_px) * p.input_height_px, pad);
  outputs_.clear();
  if (Status s = runModel(chw_, outputs_); !s) {
    return {s.code(), config_.where + ": the model does not run on a " +
                          std::to_string(p.input_width_px) + "x" +
                          std::to_string(p.input_height_px) +
                          " input (preprocess.input_width_px / input_height_px): " + s.message()};
  }
  if (outputs_.size() != static_cast<std::size_t>(decoder_.outputCount())) {
    return {ErrorCode::kSizeMismatch, config_.where + ": the model gives " +
                                          std::to_string(outputs_.size()) +
                                          " outputs, the detector section asks for " +
                                          std::to_string(decoder_.outputCount())};
  }
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    const YoloTensorView& v = outputs_[i];
    if (!decoder_.shapeMatches(static_cast<int>(i), v)) {
      const std::string name =
          i < config_.output_names.size() ? " '" + config_.output_names[i] + "'" : "";
      return {ErrorCode::kSizeMismatch,
              config_.where + ": output " + std::to_string(i) + name + " is " +
                  shapeText(v.dims.data(), v.rank) + " but the detector section (head, " +
                  "num_classes, reg_max, strides, anchors, layout) and the input size make " +
                  decoder_.expectedShape(static_cast<int>(i))};
    }
  }
  return Status::ok();
}

Status YoloDetectorBase::detect(const EncoderInput& input, const std::vector<std::string>& classes,
                                std::vector<Detection>& out) {
  out.clear();
  const RgbImageView& rgb = input.rgb;
  if (rgb.rgb == nullptr || rgb.width_px <= 0 || rgb.height_px <= 0) {
    ++frames_rejected_;
    return invalid(config_.where + ": the detector needs an RGB image (got an empty one)");
  }
  matcher_.update(classes);
  unknown_class_requests_ += static_cast<std::uint64_t>(matcher_.unknownInCurrent());
  const auto mask = matcher_.mask();
  if (std::find(mask.begin(), mask.end(), std::uint8_t{1}) == mask.end()) return Status::ok();

  InputTransform transform;
  if (Status s = preprocessImage(rgb, config_.preprocessing, chw_, &transform); !s) {
    ++frames_rejected_;
    return {s.code(), config_.where + ": frame rejected: " + s.message()};
  }
  outputs_.clear();
  Status s = runModel(chw_, outputs_);
  if (s) s = decoder_.decode(outputs_, mask, transform, rgb.width_px, rgb.height_px, boxes_);
  if (!s) {
    ++frames_rejected_;
    return {s.code(), config_.where + ": frame rejected: " + s.message()};
  }
  ++frames_detected_;
  for (const YoloBox& b : boxes_) {
    Detection& d = out.emplace_back();
    d.label = matcher_.label(b.class_index);
    d.score = std::clamp(b.score, 0.0f, 1.0f);  // a "probabilities" head may overshoot
    d.box = toPixelBox(b);
    d.instance_id = 0;
  }
  return Status::ok();
}

}  // namespace divnav::models
