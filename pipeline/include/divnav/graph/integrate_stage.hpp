#pragma once
/// @file integrate_stage.hpp
/// Feature integration (dataflow.md): pairs each observation with its patch embeddings (same
/// source_seq) and publishes the frame's sparse cell measurements. Stateless apart from scratch.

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
};

class IntegrateStage final : public dataflow::Stage {
 public:
  IntegrateStage(std::string name, const IntegrateStageConfig& config);
  Status connect(dataflow::Bus& bus) override;
  void tick(const dataflow::TickContext& ctx) override;

  std::uint64_t framesIntegrated() const noexcept { return frames_; }

 private:
  IntegrateStageConfig config_;
  FeatureIntegrator integrator_;
  dataflow::Subscription<dataflow::ObservationMsg> observations_;
  dataflow::Subscription<dataflow::PatchEmbeddingsMsg> patches_;
  dataflow::Publisher<dataflow::CellMeasurementsMsg> out_;
  dataflow::MessageRef<dataflow::ObservationMsg> held_observation_;
  dataflow::MessageRef<dataflow::PatchEmbeddingsMsg> held_patches_;
  std::uint64_t frames_ = 0;
};

}  // namespace divnav::graph
