#pragma once
/// @file integrate_stage.hpp
/// Feature integration (dataflow.md): pairs each observation with its patch embeddings (same
/// source_seq) and publishes the frame's sparse cell measurements. Stateless apart from scratch
/// and the halves of frames waiting for their partner.

#include <Eigen/Core>

#include <array>
#include <cstddef>

#include "divnav/dataflow/cell_measurements_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/map/map_config.hpp"

namespace divnav::graph {

struct IntegrateStageConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  IntegrationConfig integration = IntegrationConfig::simulation();
  /// A frame whose camera moved more than max_pose_jump_m + max_speed_mps x (the stamp gap to the
  /// last integrated frame) is a teleport (a relocalisation jump, a corrupt pose): rejected and
  /// counted. relocalise_after such frames in a row that agree with each other are taken as the
  /// new position (logged). 0 turns the check off.
  double max_pose_jump_m = 2.0;
  double max_speed_mps = 2.0;
  int relocalise_after = 3;
};

class IntegrateStage final : public dataflow::Stage {
 public:
  IntegrateStage(std::string name, const IntegrateStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  std::uint64_t framesIntegrated() const noexcept { return frames_; }

  /// Halves (an observation, or patch embeddings) held per input while their partner is on its
  /// way: frames that arrive out of order (k+1 before k, or the next observation before this
  /// one's embeddings) are all paired. A half more than this many frames older than the newest
  /// frame integrated is given up and counted lost.
  static constexpr std::size_t kPairSlots = 3;

 private:
  IntegrateStageConfig config_;
  FeatureIntegrator integrator_;
  dataflow::Subscription<dataflow::ObservationMsg> observations_;
  dataflow::Subscription<dataflow::PatchEmbeddingsMsg> patches_;
  dataflow::Publisher<dataflow::CellMeasurementsMsg> out_;
  std::array<dataflow::MessageRef<dataflow::ObservationMsg>, kPairSlots> held_observations_;
  std::array<dataflow::MessageRef<dataflow::PatchEmbeddingsMsg>, kPairSlots> held_patches_;
  std::uint64_t newest_integrated_seq_ = 0;
  std::uint64_t frames_ = 0;
  // The teleport check: the last integrated camera position and the run of jumped frames.
  bool have_position_ = false;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
  std::int64_t last_stamp_ns_ = 0;
  int jumped_run_ = 0;
  Eigen::Vector3d jumped_position_ = Eigen::Vector3d::Zero();
  std::int64_t jumped_stamp_ns_ = 0;

  /// kBadPose if the frame teleported (see IntegrateStageConfig); updates the run of jumps.
  Status checkJump(const Eigen::Vector3d& position, std::int64_t stamp_ns);
  /// Holds `half` among `held`: a copy of a held source_seq replaces it; when every slot is
  /// taken the oldest half (which may be `half`) is given up, counted lost; so is a half too old
  /// to pair.
  template <typename Msg>
  void hold(dataflow::MessageRef<Msg> half, std::array<dataflow::MessageRef<Msg>, kPairSlots>& held,
            const char* what);
  /// More than kPairSlots frames older than the newest frame integrated.
  bool tooOldToPair(std::uint64_t seq) const noexcept {
    return seq + kPairSlots < newest_integrated_seq_;
  }
  /// Gives up (counted lost) the halves too old to pair (see kPairSlots).
  template <typename Msg>
  void dropTooOld(std::array<dataflow::MessageRef<Msg>, kPairSlots>& held, const char* what);
  /// Integrates the frame of one complete pair and publishes its cell measurements.
  void integratePair(const dataflow::ObservationMsg& obs,
                     const dataflow::PatchEmbeddingsMsg& patches, const dataflow::TickContext& ctx);
};

}  // namespace divnav::graph
