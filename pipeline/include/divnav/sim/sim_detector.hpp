#pragma once
/// @file sim_detector.hpp
/// SIMULATION ONLY. A simulated open-vocabulary detector (stand-in for YOLOv7 / YOLO-World).
///
/// For each asked class and each instance visible in the label image (structure excluded):
/// - same category (synonyms and fine names map to their category): detected with probability
///   recall(pixels, distance) = max_recall * pixels / (pixels + area_half_px) * distance factor
///   (1 up to near_m, falling linearly to far_recall_factor at far_m and beyond); 0 below
///   min_pixels;
/// - a similar category (same similarity group, vocabulary.hpp): a confusion, reported under the
///   asked label with probability confusion_probability * recall / max_recall;
/// - plus, per asked class and frame, a spurious box with probability false_positive_rate.
/// Boxes are the instance's pixel bounding box; Detection::instance_id is the instance it fired on
/// (ground truth, for evaluation only; the label at a spurious box's centre).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "divnav/perception/detector.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {

struct SimDetectorConfig {
  double max_recall = 0.9;
  double area_half_px = 120.0;
  int min_pixels = 12;
  double near_m = 1.5;
  double far_m = 6.0;
  double far_recall_factor = 0.3;
  double confusion_probability = 0.1;
  double false_positive_rate = 0.02;
  std::uint64_t seed = 5;

  Status validate() const;
};

class SimDetector final : public Detector {
 public:
  /// The scene must outlive the detector.
  static Expected<SimDetector> create(const Scene& scene, const SimDetectorConfig& config);

  /// Camera pose of the next frames (for the distance term); without one, distance is ignored.
  void setCameraPosition(double x_m, double y_m, double z_m) override {
    camera_position_W_ = Eigen::Vector3d(x_m, y_m, z_m);
  }
  void clearCameraPose() { camera_position_W_.reset(); }

  /// kInvalidArgument without a label image; kOutOfRange for a label id not in the scene
  /// (out cleared). Allocation-free apart from the output detections' strings after warm-up.
  /// NOT thread safe.
  Status detect(const EncoderInput& input, const std::vector<std::string>& classes,
                std::vector<Detection>& out) override;

  /// The recall model (probability of detecting a visible instance of the asked category).
  double recall(int pixels, double distance_m) const noexcept;

 private:
  SimDetector(const Scene& scene, const SimDetectorConfig& config);

  const Scene* scene_;
  SimDetectorConfig config_;
  SimRandom rng_;
  std::optional<Eigen::Vector3d> camera_position_W_;
  std::vector<int> pixels_;  ///< Per instance id (scratch).
  std::vector<PixelBox> boxes_;
  std::vector<std::uint32_t> visible_;
  std::vector<std::string> class_categories_;
  std::vector<std::string> categories_for_;  ///< The classes class_categories_ belong to.
};

}  // namespace divnav::sim
