// SIMULATION ONLY: simulated open-vocabulary detector.
#include "divnav/sim/sim_detector.hpp"

#include <algorithm>
#include <cmath>

#include "divnav/sim/vocabulary.hpp"

namespace divnav::sim {

Status SimDetectorConfig::validate() const {
  const auto prob = [](double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; };
  if (!prob(max_recall) || !prob(far_recall_factor) || !prob(confusion_probability) ||
      !prob(false_positive_rate)) {
    return {ErrorCode::kInvalidArgument, "detector probabilities must be in [0, 1]"};
  }
  if (!std::isfinite(area_half_px) || area_half_px < 0.0 || min_pixels < 1) {
    return {ErrorCode::kInvalidArgument, "need area_half_px >= 0 and min_pixels >= 1"};
  }
  if (!std::isfinite(near_m) || !std::isfinite(far_m) || near_m < 0.0 || far_m <= near_m) {
    return {ErrorCode::kInvalidArgument, "need 0 <= near_m < far_m"};
  }
  return Status::ok();
}

Expected<SimDetector> SimDetector::create(const Scene& scene, const SimDetectorConfig& config) {
  if (Status s = config.validate(); !s) return s;
  return SimDetector(scene, config);
}

SimDetector::SimDetector(const Scene& scene, const SimDetectorConfig& config)
    : scene_(&scene), config_(config), rng_(deriveSeed(config.seed, "detector")) {
  pixels_.assign(scene.instances.size() + 1, 0);
  boxes_.assign(scene.instances.size() + 1, PixelBox{});
  visible_.reserve(scene.instances.size());
}

double SimDetector::recall(int pixels, double distance_m) const noexcept {
  if (pixels < config_.min_pixels) return 0.0;
  const double area = static_cast<double>(pixels) / (pixels + config_.area_half_px);
  double factor = 1.0;
  if (std::isfinite(distance_m) && distance_m > config_.near_m) {
    const double f =
        std::min(1.0, (distance_m - config_.near_m) / (config_.far_m - config_.near_m));
    factor = 1.0 - f * (1.0 - config_.far_recall_factor);
  }
  return config_.max_recall * area * factor;
}

Status SimDetector::detect(const EncoderInput& input, const std::vector<std::string>& classes,
                           std::vector<Detection>& out) {
  out.clear();
  const LabelImageView& labels = input.labels;
  if (labels.instance_id == nullptr || labels.width_px <= 0 || labels.height_px <= 0) {
    return {ErrorCode::kInvalidArgument,
            "the simulated detector needs the label image (simulation only)"};
  }
  const auto max_id = static_cast<std::uint32_t>(scene_->instances.size());
  const int W = labels.width_px, H = labels.height_px;
  visible_.clear();
  Status status = Status::ok();
  for (int v = 0; v < H && status.isOk(); ++v) {
    const std::uint32_t* row = labels.instance_id + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < W; ++u) {
      const std::uint32_t id = row[u];
      if (id == 0) continue;
      if (id > max_id) {
        status = {ErrorCode::kOutOfRange,
                  "label id " + std::to_string(id) + " is not an instance of the scene"};
        break;
      }
      if (pixels_[id]++ == 0) {
        visible_.push_back(id);
        boxes_[id] = {u, v, u + 1, v + 1};
      } else {
        PixelBox& b = boxes_[id];
        b.x_min_px = std::min(b.x_min_px, u);
        b.x_max_px = std::max(b.x_max_px, u + 1);
        b.y_min_px = std::min(b.y_min_px, v);
        b.y_max_px = std::max(b.y_max_px, v + 1);
      }
    }
  }
  if (!status) {
    for (const std::uint32_t id : visible_) pixels_[id] = 0;
    return status;
  }
  std::sort(visible_.begin(), visible_.end());  // deterministic order
  if (classes != categories_for_) {             // a new query: map its texts to categories once
    categories_for_ = classes;
    class_categories_.resize(classes.size());
    for (std::size_t c = 0; c < classes.size(); ++c)
      class_categories_[c] = detectorCategory(classes[c]);
  }

  for (std::size_t c = 0; c < classes.size(); ++c) {
    const std::string& wanted = class_categories_[c];
    for (const std::uint32_t id : visible_) {
      const Instance& inst = scene_->instances[id - 1];
      if (inst.kind == InstanceKind::kStructure || wanted.empty()) continue;
      const double distance =
          camera_position_W_ ? inst.bounds.distanceTo(*camera_position_W_) : 0.0;
      const double p = recall(pixels_[id], distance);
      if (inst.category == wanted) {
        if (rng_.bernoulli(p)) {
          const float score = static_cast<float>(std::clamp(
              0.45 + 0.5 * p / std::max(config_.max_recall, 1e-9) + 0.05 * rng_.gaussian(), 0.05,
              0.99));
          out.push_back({classes[c], score, boxes_[id], id});
        }
      } else if (similarCategories(inst.category, wanted)) {
        const double q = config_.confusion_probability * p / std::max(config_.max_recall, 1e-9);
        if (rng_.bernoulli(q)) {
          const float score = static_cast<float>(rng_.uniform(0.25, 0.6));
          out.push_back({classes[c], score, boxes_[id], id});
        }
      }
    }
    if (rng_.bernoulli(config_.false_positive_rate)) {
      const int bw = rng_.uniformInt(std::max(2, W / 25), std::max(3, W / 6));
      const int bh = rng_.uniformInt(std::max(2, H / 25), std::max(3, H / 6));
      const int x0 = rng_.uniformInt(0, std::max(0, W - bw));
      const int y0 = rng_.uniformInt(0, std::max(0, H - bh));
      const PixelBox b{x0, y0, std::min(W, x0 + bw), std::min(H, y0 + bh)};
      const std::uint32_t centre_id =
          labels.instance_id[static_cast<std::size_t>((b.y_min_px + b.y_max_px) / 2) * W +
                             (b.x_min_px + b.x_max_px) / 2];
      out.push_back({classes[c], static_cast<float>(rng_.uniform(0.2, 0.5)), b, centre_id});
    }
  }
  for (const std::uint32_t id : visible_) pixels_[id] = 0;
  return Status::ok();
}

}  // namespace divnav::sim
