#pragma once
/// @file lvlm_validator.hpp
/// Validation by an LVLM (paper III-E, step V): the camera image goes as a base64 data URL in an
/// `image_url` content part, the instruction and decomposition as JSON data in a text part.

#include <memory>
#include <string>
#include <string_view>

#include "divnav/language/lvlm_client.hpp"
#include "divnav/language/prompt_template.hpp"
#include "divnav/language/validator.hpp"

namespace divnav {

struct LvlmValidatorConfig {
  bool use_png = false;          ///< JPEG (smaller) by default.
  int jpeg_quality = 85;         ///< 1..100.
  int max_image_side_px = 1024;  ///< Larger frames are scaled down (the box with them).
  std::size_t max_reason_bytes = 300;
};

/// Checks a validation reply strictly: exactly {"primary_present": bool, "constraint_holds": bool,
/// "reason": string of at most max_reason_bytes}. Errors: kParse with the reason. Thread safe.
Expected<ValidationResult> parseValidationReply(std::string_view content,
                                                std::size_t max_reason_bytes);

/// Encodes an RGB frame as "data:image/jpeg;base64,..." (or png). Errors: kInvalidArgument for an
/// empty or implausible image, kInternal if OpenCV cannot encode. `scale` is set to the factor
/// applied to the image (<= 1). Thread safe.
Expected<std::string> encodeImageDataUrl(const RgbImageView& image,
                                         const LvlmValidatorConfig& config,
                                         double* scale = nullptr);

/// Standard base64 (RFC 4648, with padding). Thread safe.
std::string base64Encode(const unsigned char* data, std::size_t size);

/// NOT thread safe (owns one LvlmClient).
class LvlmValidator final : public Validator {
 public:
  /// `prompts`: the "validate" PromptSet; the user template may use {{instruction_json}},
  /// {{primary_json}}, {{constraints_json}} (the stated constraints, statedConstraints(): a list
  /// of {"relation", "object"}; never the inferred or implied targets of the decomposition, which
  /// only steered the search), {{box_json}}.
  LvlmValidator(std::unique_ptr<LvlmClient> client, PromptSet prompts,
                LvlmValidatorConfig config = {});

  /// Blocking. An error (bad image, service failure, bad reply: logged at warn) means
  /// "not validated"; callers treat it as not confirmed.
  Expected<ValidationResult> validate(const ValidationRequest& request) override;

  /// The chat messages for a request (for tests).
  Expected<nlohmann::json> buildMessages(const ValidationRequest& request) const;
  LvlmClient& client() noexcept { return *client_; }

 private:
  std::unique_ptr<LvlmClient> client_;
  PromptSet prompts_;
  LvlmValidatorConfig config_;
};

}  // namespace divnav
