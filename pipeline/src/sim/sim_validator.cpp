// SIMULATION ONLY: simulated validator (LVLM stand-in).
#include "divnav/sim/sim_validator.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "divnav/sim/scene_relations.hpp"
#include "divnav/sim/vocabulary.hpp"

namespace divnav::sim {

Status SimValidatorConfig::validate() const {
  const auto prob = [](double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; };
  if (!prob(false_reject_rate) || !prob(false_accept_rate)) {
    return {ErrorCode::kInvalidArgument, "validator error rates must be in [0, 1]"};
  }
  if (min_pixels < 1 || !std::isfinite(box_margin) || box_margin < 0.0 || box_margin > 2.0) {
    return {ErrorCode::kInvalidArgument, "need min_pixels >= 1 and box_margin in [0, 2]"};
  }
  return Status::ok();
}

Expected<SimValidator> SimValidator::create(const Scene& scene, const SimValidatorConfig& config) {
  if (Status s = config.validate(); !s) return s;
  return SimValidator(scene, config);
}

SimValidator::SimValidator(const Scene& scene, const SimValidatorConfig& config)
    : scene_(&scene), config_(config), rng_(deriveSeed(config.seed, "validator")) {}

Expected<ValidationResult> SimValidator::groundTruth(const ValidationRequest& request) const {
  const LabelImageView& labels = request.image.labels;
  if (labels.instance_id == nullptr || labels.width_px <= 0 || labels.height_px <= 0) {
    return Status{ErrorCode::kInvalidArgument,
                  "the simulated validator needs the label image (simulation only)"};
  }
  const PixelBox& b = request.box;
  if (b.x_max_px <= b.x_min_px || b.y_max_px <= b.y_min_px) {
    return Status{ErrorCode::kInvalidArgument, "validation box is empty"};
  }
  const int mx = static_cast<int>(std::lround(config_.box_margin * (b.x_max_px - b.x_min_px)));
  const int my = static_cast<int>(std::lround(config_.box_margin * (b.y_max_px - b.y_min_px)));
  const int x0 = std::max(0, b.x_min_px - mx), x1 = std::min(labels.width_px, b.x_max_px + mx);
  const int y0 = std::max(0, b.y_min_px - my), y1 = std::min(labels.height_px, b.y_max_px + my);
  if (x0 >= x1 || y0 >= y1) {
    return Status{ErrorCode::kInvalidArgument, "validation box lies outside the image"};
  }
  std::map<std::uint32_t, int> pixels;
  for (int v = y0; v < y1; ++v) {
    for (int u = x0; u < x1; ++u) {
      const std::uint32_t id =
          labels.instance_id[static_cast<std::size_t>(v) * labels.width_px + u];
      if (id != 0) ++pixels[id];
    }
  }
  ValidationResult result;
  const std::string primary_text =
      request.decomposition.primary.empty() ? std::string() : request.decomposition.primary;
  // "blue bottle": the category, then the attributes as part of the constraint.
  const AttributedCategory parts = splitAttributes(primary_text);
  const std::string& primary = parts.category;
  if (primary.empty()) {
    result.reason = "simulated validator: primary target \"" + primary_text +
                    "\" is not a category the simulator knows";
    return result;
  }
  // A fine-grained name ("mantel clock") is that object, not any clock.
  const std::string fine = fineNameOf(primary_text);
  std::vector<const Instance*> candidates;
  for (const auto& [id, count] : pixels) {
    const Instance* inst = scene_->findInstance(id);
    if (inst != nullptr && inst->category == primary && count >= config_.min_pixels &&
        (fine.empty() || inst->attributes.fine_name == fine)) {
      candidates.push_back(inst);
    }
  }
  result.primary_present = !candidates.empty();
  if (!result.primary_present) {
    result.reason =
        "simulated validator: no " + (fine.empty() ? primary : fine) + " visible in the box";
    return result;
  }
  std::string skipped;
  bool any_constraint = !parts.attributes.empty();
  const Instance* satisfying = nullptr;
  // Only what the instruction states is checked: an inferred place ("cup" -> in the kitchen)
  // or an implied object only steered the search.
  const std::vector<const DecomposedTarget*> constraints = statedConstraints(request.decomposition);
  for (const Instance* inst : candidates) {
    const Attributes& a = inst->attributes;
    bool all = attributesMatch(parts.attributes, a.colour, a.material, a.size);
    for (const DecomposedTarget* t : constraints) {
      const auto holds = relationHolds(*scene_, *inst, t->relation, t->text);
      if (!holds) {
        if (skipped.find(t->text) == std::string::npos)
          skipped += " '" + t->relation + " " + t->text + "'";
        continue;
      }
      any_constraint = true;
      all = all && *holds;
    }
    if (all) {
      satisfying = inst;
      break;
    }
  }
  result.constraint_holds = satisfying != nullptr;
  const Instance* shown = satisfying != nullptr ? satisfying : candidates.front();
  result.reason =
      "simulated validator: " + primary + " #" + std::to_string(shown->id) + " is visible; " +
      (any_constraint
           ? (result.constraint_holds ? "the constraint holds" : "the constraint does not hold")
           : "no constraint to check");
  if (!skipped.empty()) result.reason += "; not understood, skipped:" + skipped;
  return result;
}

Expected<ValidationResult> SimValidator::validate(const ValidationRequest& request) {
  auto truth = groundTruth(request);
  if (!truth) return truth;
  ValidationResult r = *truth;
  const double u = rng_.uniform01();
  if (r.confirmed()) {
    if (u < config_.false_reject_rate) {
      r.constraint_holds = false;
      r.reason += " (simulated false rejection)";
    }
  } else if (u < config_.false_accept_rate) {
    r.primary_present = true;
    r.constraint_holds = true;
    r.reason += " (simulated false acceptance)";
  }
  return r;
}

}  // namespace divnav::sim
