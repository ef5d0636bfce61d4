// Built only with libtorch (DIVNAV_HAVE_TORCH).
#include "divnav/models/torchscript_detector.hpp"

#include <ATen/Parallel.h>
#include <torch/script.h>

#include <filesystem>

namespace divnav::models {

namespace {

/// libtorch's messages carry the TorchScript call stack after the first line.
std::string firstLine(const char* what) {
  std::string s(what);
  const std::size_t end = s.find('\n');
  if (end != std::string::npos) s.resize(end);
  return s.substr(0, 400);
}

}  // namespace

struct TorchscriptYoloDetector::Module {
  torch::jit::Module module;
  std::string method;
  std::vector<torch::jit::IValue> inputs;  ///< Reused: one slot.
  std::vector<at::Tensor> outputs;         ///< Keep the output tensors alive for the views.
};

Expected<std::unique_ptr<TorchscriptYoloDetector>> TorchscriptYoloDetector::create(
    const YoloDetectorConfig& config) {
  const std::string& where = config.where;
  if (Status s = config.preprocessing.validate(); !s) {
    return Status(s.code(), where + ": preprocess: " + s.message());
  }
  auto decoder = YoloDecoder::create(config.decode);
  if (!decoder) {
    return Status(decoder.status().code(), where + ": detector: " + decoder.status().message());
  }
  if (config.preprocessing.input_width_px != config.decode.input_width_px ||
      config.preprocessing.input_height_px != config.decode.input_height_px) {
    return Status(ErrorCode::kInvalidArgument,
                  where + ": the decode input size differs from the preprocessing's");
  }
  if (config.class_names.size() != static_cast<std::size_t>(config.decode.num_classes)) {
    return Status(ErrorCode::kInvalidArgument,
                  where + ": " + std::to_string(config.class_names.size()) + " class names for " +
                      std::to_string(config.decode.num_classes) + " classes");
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(config.model_path, ec)) {
    return Status(ErrorCode::kIo, where + ": the model file '" + config.model_path +
                                      "' does not exist or is not a file");
  }
  auto module = std::make_unique<Module>();
  module->method = config.method;
  try {
    if (config.threads > 0) at::set_num_threads(config.threads);
    module->module = torch::jit::load(config.model_path, torch::kCPU);
    module->module.eval();
  } catch (const c10::Error& e) {
    return Status(ErrorCode::kParse,
                  where + ": libtorch cannot load '" + config.model_path +
                      "' as a TorchScript module: " + firstLine(e.what_without_backtrace()));
  } catch (const std::exception& e) {
    return Status(ErrorCode::kParse, where + ": libtorch cannot load '" + config.model_path +
                                         "' as a TorchScript module: " + firstLine(e.what()));
  }
  if (!module->module.find_method(config.method)) {
    return Status(ErrorCode::kParse,
                  where + ": method: the module has no method '" + config.method + "'");
  }
  std::unique_ptr<TorchscriptYoloDetector> detector(
      new TorchscriptYoloDetector(config, std::move(*decoder), std::move(module)));
  if (Status s = detector->checkModelOutputs(); !s) return s;
  return detector;
}

TorchscriptYoloDetector::TorchscriptYoloDetector(YoloDetectorConfig config, YoloDecoder decoder,
                                                 std::unique_ptr<Module> module)
    : YoloDetectorBase(std::move(config), std::move(decoder)), module_(std::move(module)) {}

TorchscriptYoloDetector::~TorchscriptYoloDetector() = default;

Status TorchscriptYoloDetector::runModel(std::vector<float>& chw,
                                         std::vector<YoloTensorView>& outputs) {
  const ImagePreprocessing& p = config().preprocessing;
  Module& m = *module_;
  m.outputs.clear();
  try {
    c10::InferenceMode guard;
    m.inputs.clear();
    m.inputs.emplace_back(
        torch::from_blob(chw.data(), {1, 3, p.input_height_px, p.input_width_px}, torch::kFloat32));
    const torch::jit::IValue result = m.module.get_method(m.method)(m.inputs);
    const auto add = [&](const torch::jit::IValue& v) {
      if (!v.isTensor()) return false;
      m.outputs.push_back(v.toTensor().to(torch::kCPU, torch::kFloat32).contiguous());
      return true;
    };
    bool ok = true;
    if (result.isTensor()) {
      ok = add(result);
    } else if (result.isTuple()) {
      for (const auto& e : result.toTupleRef().elements()) ok = ok && add(e);
    } else if (result.isList()) {
      for (const auto& e : result.toListRef()) ok = ok && add(e);
    } else {
      ok = false;
    }
    if (!ok) {
      return {ErrorCode::kSizeMismatch, "the TorchScript method '" + m.method +
                                            "' must return a tensor or a tuple / list of tensors"};
    }
  } catch (const c10::Error& e) {
    return {ErrorCode::kInternal,
            "the TorchScript forward failed: " + firstLine(e.what_without_backtrace())};
  } catch (const std::exception& e) {
    return {ErrorCode::kInternal, "the TorchScript forward failed: " + firstLine(e.what())};
  }
  for (const at::Tensor& t : m.outputs) {
    if (t.dim() > 5) return {ErrorCode::kSizeMismatch, "an output has more than 5 dimensions"};
    YoloTensorView v;
    v.data = t.data_ptr<float>();
    v.rank = static_cast<int>(t.dim());
    for (int d = 0; d < v.rank; ++d) v.dims[static_cast<std::size_t>(d)] = t.size(d);
    outputs.push_back(v);
  }
  return Status::ok();
}

}  // namespace divnav::models
