#include "divnav/language/lvlm_validator.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "divnav/language/decomposition_json.hpp"
#include "divnav/language/instruction_sanitizer.hpp"

namespace divnav {
namespace {

using nlohmann::json;

constexpr int kMaxInputSidePx = 16384;

Status reject(const std::string& why) {
  return Status(ErrorCode::kParse, "LVLM validation reply rejected: " + why);
}

std::string dumpData(const json& j) {
  return j.dump(-1, ' ', true, json::error_handler_t::replace);
}

}  // namespace

std::string base64Encode(const unsigned char* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const unsigned v = (unsigned{data[i]} << 16) | (unsigned{data[i + 1]} << 8) | data[i + 2];
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back(kAlphabet[v & 63]);
  }
  if (i < size) {
    unsigned v = unsigned{data[i]} << 16;
    if (i + 1 < size) v |= unsigned{data[i + 1]} << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

Expected<std::string> encodeImageDataUrl(const RgbImageView& image,
                                         const LvlmValidatorConfig& config, double* scale) {
  if (image.rgb == nullptr || image.width_px <= 0 || image.height_px <= 0 ||
      image.width_px > kMaxInputSidePx || image.height_px > kMaxInputSidePx) {
    return Status(ErrorCode::kInvalidArgument, "validation image is empty or implausible (" +
                                                   std::to_string(image.width_px) + "x" +
                                                   std::to_string(image.height_px) + ")");
  }
  // OpenCV only reads the pixels; the const_cast never leads to a write.
  const cv::Mat rgb(image.height_px, image.width_px, CV_8UC3,
                    const_cast<std::uint8_t*>(image.rgb));  // NOLINT
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  double s = 1.0;
  const int side = std::max(image.width_px, image.height_px);
  if (config.max_image_side_px > 0 && side > config.max_image_side_px) {
    s = static_cast<double>(config.max_image_side_px) / side;
    cv::Mat small;
    cv::resize(bgr, small,
               cv::Size(std::max(1, static_cast<int>(std::lround(image.width_px * s))),
                        std::max(1, static_cast<int>(std::lround(image.height_px * s)))),
               0, 0, cv::INTER_AREA);
    bgr = small;
  }
  if (scale != nullptr) *scale = s;
  std::vector<unsigned char> bytes;
  std::vector<int> params;
  if (!config.use_png) params = {cv::IMWRITE_JPEG_QUALITY, std::clamp(config.jpeg_quality, 1, 100)};
  bool ok = false;
  try {
    ok = cv::imencode(config.use_png ? ".png" : ".jpg", bgr, bytes, params);
  } catch (const cv::Exception& e) {
    return Status(ErrorCode::kInternal, std::string("image encoding failed: ") + e.what());
  }
  if (!ok) return Status(ErrorCode::kInternal, "image encoding failed");
  return std::string(config.use_png ? "data:image/png;base64," : "data:image/jpeg;base64,") +
         base64Encode(bytes.data(), bytes.size());
}

Expected<ValidationResult> parseValidationReply(std::string_view content,
                                                std::size_t max_reason_bytes) {
  const json reply = json::parse(content.begin(), content.end(), nullptr, false);
  if (reply.is_discarded()) return reject("content is not valid JSON");
  if (!reply.is_object()) return reject("the reply is not an object");
  for (const char* key : {"primary_present", "constraint_holds", "reason"}) {
    if (!reply.contains(key)) return reject(std::string("no '") + key + "'");
  }
  if (reply.size() != 3) return reject("the reply has unknown keys");
  const json& present = reply.at("primary_present");
  const json& holds = reply.at("constraint_holds");
  const json& reason = reply.at("reason");
  if (!present.is_boolean()) return reject("primary_present is not a boolean");
  if (!holds.is_boolean()) return reject("constraint_holds is not a boolean");
  if (!reason.is_string()) return reject("reason is not a string");
  ValidationResult result;
  result.primary_present = present.get<bool>();
  result.constraint_holds = holds.get<bool>();
  result.reason = reason.get<std::string>();
  if (result.reason.size() > max_reason_bytes) {
    return reject("reason is longer than " + std::to_string(max_reason_bytes) + " bytes");
  }
  std::replace_if(
      result.reason.begin(), result.reason.end(),
      [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7F; }, ' ');
  return result;
}

LvlmValidator::LvlmValidator(std::unique_ptr<LvlmClient> client, PromptSet prompts,
                             LvlmValidatorConfig config)
    : client_(std::move(client)), prompts_(std::move(prompts)), config_(config) {
  nlohmann::json schema = prompts_.schema;
  try {
    schema["properties"]["reason"]["maxLength"] = config_.max_reason_bytes;
    prompts_.schema = std::move(schema);
  } catch (const json::exception& e) {
    spdlog::warn("validate: schema file has an unexpected shape ({}); sent unchanged", e.what());
  }
}

Expected<json> LvlmValidator::buildMessages(const ValidationRequest& request) const {
  const RgbImageView& img = request.image.rgb;
  double scale = 1.0;
  auto url = encodeImageDataUrl(img, config_, &scale);
  if (!url) return url.status();
  const PixelBox& b = request.box;
  if (b.x_min_px < 0 || b.y_min_px < 0 || b.x_max_px > img.width_px || b.y_max_px > img.height_px ||
      b.x_min_px >= b.x_max_px || b.y_min_px >= b.y_max_px) {
    return Status(ErrorCode::kInvalidArgument, "detection box is empty or outside the image");
  }
  auto instruction = sanitizeInstruction(request.instruction);
  if (!instruction) return instruction.status();
  auto scaled = [scale](int v) { return static_cast<int>(std::lround(v * scale)); };
  const json box = {{"x_min", scaled(b.x_min_px)},
                    {"y_min", scaled(b.y_min_px)},
                    {"x_max", scaled(b.x_max_px)},
                    {"y_max", scaled(b.y_max_px)}};
  // The typed relations when the decomposer gave them (issue 17: their kind says whether the
  // primary must be in / near / between the objects or away from them), else the stated targets.
  json constraints = json::array();
  if (!request.decomposition.relations.empty()) {
    for (const RelationConstraint& r : request.decomposition.relations) {
      json c = {{"relation", r.relation},
                {"kind", std::string(relationKindName(r.kind))},
                {"objects", r.related}};
      if (r.radius_m) c["distance_m"] = *r.radius_m;
      constraints.push_back(std::move(c));
    }
  } else {
    for (const DecomposedTarget* t : statedConstraints(request.decomposition)) {
      constraints.push_back({{"relation", t->relation}, {"objects", json::array({t->text})}});
    }
  }
  const std::map<std::string, std::string> values = {
      {"instruction_json", dumpData(json(*instruction))},
      {"primary_json", dumpData(json(request.decomposition.primary))},
      {"constraints_json", dumpData(constraints)},
      {"box_json", dumpData(box)}};
  auto system = prompts_.system.render(values);
  if (!system) return system.status();
  auto user = prompts_.user.render(values);
  if (!user) return user.status();
  return json::array(
      {{{"role", "system"}, {"content", *system}},
       {{"role", "user"},
        {"content", json::array({{{"type", "text"}, {"text", *user}},
                                 {{"type", "image_url"}, {"image_url", {{"url", *url}}}}})}}});
}

Expected<ValidationResult> LvlmValidator::validate(const ValidationRequest& request) {
  auto messages = buildMessages(request);
  if (!messages) return messages.status();
  auto content = client_->complete(*messages, prompts_.schema_name, prompts_.schema);
  if (!content) {
    spdlog::warn("validate: LVLM call failed: {}", content.status().toString());
    return content.status();
  }
  auto result = parseValidationReply(*content, config_.max_reason_bytes);
  if (!result) spdlog::warn("validate: {}", result.status().toString());
  return result;
}

}  // namespace divnav
