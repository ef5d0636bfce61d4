// models::loadDetector: a detector model card's `detector:` section (docs/perception.md,
// "Detector cards") -> the OpenCV DNN or the TorchScript YOLO detector.
#include "divnav/models/model_card.hpp"
#include "divnav/models/model_loader.hpp"
#include "divnav/models/opencv_yolo_detector.hpp"
#include "divnav/models/yolo_decode.hpp"
#include "divnav/models/yolo_detector_base.hpp"
#if DIVNAV_HAVE_TORCH
#include "divnav/models/torchscript_detector.hpp"
#endif

namespace divnav::models {

namespace {

/// A list of strings (`outputs`).
Expected<std::vector<std::string>> getStrings(const CardSection& s, const char* key) {
  const YAML::Node v = s.node()[key];
  if (!v.IsSequence() || v.size() == 0) return s.error(key, "must be a list of names");
  std::vector<std::string> out;
  for (const auto& item : v) {
    if (!item.IsScalar() || item.Scalar().empty()) return s.error(key, "must be a list of names");
    out.push_back(item.Scalar());
  }
  return out;
}

/// A list of positive integers (`strides`).
Expected<std::vector<int>> getInts(const CardSection& s, const char* key) {
  const YAML::Node v = s.node()[key];
  const char* what = "must be a list of integers > 0";
  if (!v.IsSequence() || v.size() == 0) return s.error(key, what);
  std::vector<int> out;
  for (const auto& item : v) {
    if (!item.IsScalar()) return s.error(key, what);
    try {
      out.push_back(item.as<int>());
    } catch (const std::exception&) {
      return s.error(key, std::string(what) + ", got '" + item.Scalar() + "'");
    }
    if (out.back() <= 0) return s.error(key, what, ErrorCode::kInvalidArgument);
  }
  return out;
}

/// `anchors`: one list per level of w, h pairs in input pixels ([[12,16, 19,36, 40,28], ...]).
Expected<std::vector<std::vector<std::array<float, 2>>>> getAnchors(const CardSection& s) {
  const YAML::Node v = s.node()["anchors"];
  const char* what = "must be a list (one per stride) of lists of w, h pairs in input pixels";
  if (!v.IsSequence() || v.size() == 0) return s.error("anchors", what);
  std::vector<std::vector<std::array<float, 2>>> out;
  for (const auto& level : v) {
    if (!level.IsSequence() || level.size() == 0 || level.size() % 2 != 0) {
      return s.error("anchors", what);
    }
    auto& l = out.emplace_back();
    for (std::size_t i = 0; i < level.size(); i += 2) {
      try {
        l.push_back({level[i].as<float>(), level[i + 1].as<float>()});
      } catch (const std::exception&) {
        return s.error("anchors", what);
      }
    }
  }
  return out;
}

Status detectorError(const ModelCard& card, const Status& s) {
  if (s.message().rfind("model card ", 0) == 0) return s;
  return {s.code(), card.where() + ": detector: " + s.message()};
}

Expected<YoloDetectorConfig> parseDetectorCard(const ModelCard& card) {
  if (card.kind != ModelKind::kDetector) {
    return Status(ErrorCode::kInvalidArgument,
                  card.where() + ": kind is " + toString(card.kind) + ", not detector");
  }
  if (!card.detector || card.detector.IsNull()) {
    return Status(ErrorCode::kParse, card.where() + ": detector: required for a detector");
  }
  const CardSection s(card.card_path, card.detector, "detector");
  if (Status st = s.checkKeys({"head", "class_names", "num_classes", "outputs", "strides",
                               "reg_max", "layout", "anchors", "scores", "score_threshold",
                               "nms_iou", "max_detections"});
      !st) {
    return st;
  }
  YoloDetectorConfig c;
  c.where = card.where();
  c.model_path = card.model_path;
  c.method = card.method;
  c.threads = card.threads;
  if (!card.preprocessing)
    return Status(ErrorCode::kParse, card.where() + ": preprocess: required");
  c.preprocessing = *card.preprocessing;
  YoloDecodeConfig& d = c.decode;
  d.input_width_px = c.preprocessing.input_width_px;
  d.input_height_px = c.preprocessing.input_height_px;

  auto head = s.getString("head");
  if (!head) return head.status();
  if (*head == "yolov8") {
    d.head = YoloHead::kYoloV8;
  } else if (*head == "yolov7") {
    d.head = YoloHead::kYoloV7;
  } else {
    return s.error(
        "head", "must be yolov8 (anchor-free, DFL) or yolov7 (anchor-based), got '" + *head + "'");
  }
  const bool v8 = d.head == YoloHead::kYoloV8;

  auto names_path = s.getPath("class_names");
  if (!names_path) return names_path.status();
  auto names = readClassNames(*names_path);
  if (!names) return s.error("class_names", names.status().message(), names.status().code());
  c.class_names = std::move(*names);
  auto nc = s.getInt("num_classes", static_cast<int>(c.class_names.size()));
  if (!nc) return nc.status();
  if (*nc != static_cast<int>(c.class_names.size())) {
    return s.error("num_classes",
                   "is " + std::to_string(*nc) + " but the class names file has " +
                       std::to_string(c.class_names.size()) + " names",
                   ErrorCode::kInvalidArgument);
  }
  d.num_classes = *nc;

  if (s.has("strides")) {
    auto strides = getInts(s, "strides");
    if (!strides) return strides.status();
    d.strides = *strides;
  }
  for (const int stride : d.strides) {
    if (d.input_width_px % stride != 0 || d.input_height_px % stride != 0) {
      return s.error("strides",
                     "stride " + std::to_string(stride) + " does not divide the input size " +
                         std::to_string(d.input_width_px) + "x" +
                         std::to_string(d.input_height_px) + " (preprocess.input_*_px)",
                     ErrorCode::kInvalidArgument);
    }
  }
  if (v8) {
    auto reg_max = s.getInt("reg_max", 16);
    if (!reg_max) return reg_max.status();
    if (*reg_max < 1 || *reg_max > 64) {
      return s.error("reg_max", "must be 1..64 (DFL bins per side)", ErrorCode::kInvalidArgument);
    }
    d.reg_max = *reg_max;
    if (s.has("anchors")) return s.error("anchors", "is for head yolov7 only");
    auto layout = s.getString("layout", std::string("concatenated"));
    if (!layout) return layout.status();
    if (*layout != "concatenated" && *layout != "per_level") {
      return s.error("layout",
                     "must be concatenated (one 1 x C x A output) or per_level (one "
                     "1 x C x H x W output per stride) for yolov8, got '" +
                         *layout + "'");
    }
    d.concatenated = *layout == "concatenated";
  } else {
    if (s.has("reg_max")) return s.error("reg_max", "is for head yolov8 only");
    if (!s.has("anchors")) return s.error("anchors", "required for head yolov7");
    auto anchors = getAnchors(s);
    if (!anchors) return anchors.status();
    d.anchors = *anchors;
    auto layout = s.getString("layout", std::string("channels_first"));
    if (!layout) return layout.status();
    if (*layout == "channels_first") {
      d.layout = YoloV7Layout::kChannelsFirst;
    } else if (*layout == "channels_last") {
      d.layout = YoloV7Layout::kChannelsLast;
    } else {
      return s.error("layout",
                     "must be channels_first (1 x na(5+nc) x H x W) or channels_last "
                     "(1 x na x H x W x (5+nc)) for yolov7, got '" +
                         *layout + "'");
    }
  }
  auto scores = s.getString("scores", std::string("logits"));
  if (!scores) return scores.status();
  if (*scores != "logits" && *scores != "probabilities") {
    return s.error("scores",
                   "must be logits (sigmoid applied here) or probabilities (the graph "
                   "ends with the sigmoid), got '" +
                       *scores + "'");
  }
  d.logits = *scores == "logits";
  auto threshold = s.getFloat("score_threshold", 0.25f);
  if (!threshold) return threshold.status();
  if (!(*threshold >= 0.0f && *threshold <= 1.0f)) {
    return s.error("score_threshold", "must be in [0, 1]", ErrorCode::kInvalidArgument);
  }
  d.score_threshold = *threshold;
  auto iou = s.getFloat("nms_iou", 0.45f);
  if (!iou) return iou.status();
  if (!(*iou >= 0.0f && *iou <= 1.0f)) {
    return s.error("nms_iou", "must be in [0, 1]", ErrorCode::kInvalidArgument);
  }
  d.nms_iou = *iou;
  auto max_det = s.getInt("max_detections", 100);
  if (!max_det) return max_det.status();
  if (*max_det < 1 || *max_det > 100000) {
    return s.error("max_detections", "must be 1..100000", ErrorCode::kInvalidArgument);
  }
  d.max_detections = *max_det;

  if (card.backend == ModelBackend::kOpencv) {
    if (!s.has("outputs")) {
      return s.error("outputs",
                     "required for backend opencv: the names of the graph outputs "
                     "holding the raw heads, in stride order");
    }
    auto outputs = getStrings(s, "outputs");
    if (!outputs) return outputs.status();
    c.output_names = *outputs;
  } else if (s.has("outputs")) {
    return s.error("outputs",
                   "is for backend opencv only (the TorchScript method returns its "
                   "outputs in order)");
  }
  if (Status st = YoloDecoder::create(d).status(); !st) {
    return Status(ErrorCode::kInvalidArgument, s.error("", st.message()).message());
  }
  return c;
}

}  // namespace

Expected<std::unique_ptr<Detector>> loadDetector(const std::string& card_path) {
  auto card = loadModelCard(card_path);
  if (!card) return card.status();
  auto config = parseDetectorCard(*card);
  if (!config) return config.status();
  if (card->backend == ModelBackend::kOpencv) {
    auto detector = OpenCvYoloDetector::create(*config);
    if (!detector) return detectorError(*card, detector.status());
    return std::unique_ptr<Detector>(std::move(*detector));
  }
#if DIVNAV_HAVE_TORCH
  auto detector = TorchscriptYoloDetector::create(*config);
  if (!detector) return detectorError(*card, detector.status());
  return std::unique_ptr<Detector>(std::move(*detector));
#else
  return Status(ErrorCode::kUnavailable,
                card->where() +
                    ": backend torchscript: the TorchScript component is not built "
                    "(install libtorch-dev and configure with DIVNAV_WITH_TORCH=AUTO "
                    "or ON)");
#endif
}

}  // namespace divnav::models
