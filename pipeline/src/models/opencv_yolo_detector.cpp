#include "divnav/models/opencv_yolo_detector.hpp"

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

namespace divnav::models {

struct OpenCvYoloDetector::Net {
  cv::dnn::Net net;
  std::vector<cv::String> output_names;
  std::vector<cv::Mat> outputs;  ///< Reused across frames (OpenCV reallocates only on change).
};

namespace {

std::string joined(const std::vector<cv::String>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s.empty() ? "(none)" : s;
}

}  // namespace

Expected<std::unique_ptr<OpenCvYoloDetector>> OpenCvYoloDetector::create(
    const YoloDetectorConfig& config) {
  const std::string& where = config.where;
  if (Status s = config.preprocessing.validate(); !s) {
    return Status(s.code(), where + ": preprocess: " + s.message());
  }
  auto decoder = YoloDecoder::create(config.decode);
  if (!decoder)
    return Status(decoder.status().code(), where + ": detector: " + decoder.status().message());
  if (config.preprocessing.input_width_px != config.decode.input_width_px ||
      config.preprocessing.input_height_px != config.decode.input_height_px) {
    return Status(ErrorCode::kInvalidArgument, where +
                                                   ": the decode input size differs from "
                                                   "the preprocessing's");
  }
  if (config.class_names.size() != static_cast<std::size_t>(config.decode.num_classes)) {
    return Status(ErrorCode::kInvalidArgument,
                  where + ": " + std::to_string(config.class_names.size()) + " class names for " +
                      std::to_string(config.decode.num_classes) + " classes");
  }
  if (config.output_names.size() != static_cast<std::size_t>(decoder->outputCount())) {
    return Status(ErrorCode::kInvalidArgument, where + ": detector.outputs must name " +
                                                   std::to_string(decoder->outputCount()) +
                                                   " graph output(s) for this head, " + "got " +
                                                   std::to_string(config.output_names.size()));
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(config.model_path, ec)) {
    return Status(ErrorCode::kIo, where + ": the model file '" + config.model_path +
                                      "' does not exist or is not a file");
  }
  auto net = std::make_unique<Net>();
  try {
    if (config.threads > 0) cv::setNumThreads(config.threads);
    net->net = cv::dnn::readNetFromONNX(config.model_path);
    if (net->net.empty()) throw cv::Exception(0, "empty network", "readNetFromONNX", "", 0);
    net->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    return Status(ErrorCode::kParse, where + ": OpenCV DNN cannot read '" + config.model_path +
                                         "' as an ONNX model: " + e.what());
  }
  std::vector<cv::String> graph_outputs;
  try {
    graph_outputs = net->net.getUnconnectedOutLayersNames();
  } catch (const cv::Exception&) {
  }
  for (const std::string& name : config.output_names) {
    if (net->net.getLayerId(name) < 0) {
      return Status(ErrorCode::kInvalidArgument,
                    where + ": detector.outputs: the graph has no output '" + name +
                        "' (its outputs: " + joined(graph_outputs) + ")");
    }
    net->output_names.push_back(name);
  }
  std::unique_ptr<OpenCvYoloDetector> detector(
      new OpenCvYoloDetector(config, std::move(*decoder), std::move(net)));
  if (Status s = detector->checkModelOutputs(); !s) return s;
  return detector;
}

OpenCvYoloDetector::OpenCvYoloDetector(YoloDetectorConfig config, YoloDecoder decoder,
                                       std::unique_ptr<Net> net)
    : YoloDetectorBase(std::move(config), std::move(decoder)), net_(std::move(net)) {}

OpenCvYoloDetector::~OpenCvYoloDetector() = default;

Status OpenCvYoloDetector::runModel(std::vector<float>& chw, std::vector<YoloTensorView>& outputs) {
  const ImagePreprocessing& p = config().preprocessing;
  const int sizes[4] = {1, 3, p.input_height_px, p.input_width_px};
  try {
    const cv::Mat blob(4, sizes, CV_32F, chw.data());  // no copy
    net_->net.setInput(blob);
    net_->net.forward(net_->outputs, net_->output_names);
  } catch (const cv::Exception& e) {
    return {ErrorCode::kInternal, std::string("OpenCV DNN forward failed: ") + e.what()};
  } catch (const std::exception& e) {
    return {ErrorCode::kInternal, std::string("OpenCV DNN forward failed: ") + e.what()};
  }
  for (const cv::Mat& m : net_->outputs) {
    YoloTensorView v;
    if (m.type() != CV_32F || !m.isContinuous() || m.dims > 5) {
      return {ErrorCode::kSizeMismatch,
              "an output is not a dense float tensor of at most 5 dimensions"};
    }
    v.data = m.ptr<float>();
    v.rank = m.dims;
    for (int d = 0; d < m.dims; ++d) v.dims[static_cast<std::size_t>(d)] = m.size[d];
    outputs.push_back(v);
  }
  return Status::ok();
}

}  // namespace divnav::models
