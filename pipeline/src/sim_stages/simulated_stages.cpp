#include "divnav/sim_stages/simulated_stages.hpp"

#include <spdlog/spdlog.h>

#include "divnav/graph/mission_stage.hpp"

namespace divnav::graph {

Expected<std::unique_ptr<EncodeStage>> makeSimEncodeStage(std::string name,
                                                          std::shared_ptr<const sim::Scene> scene,
                                                          const sim::SimEncoderConfig& config) {
  if (!scene) return Status(ErrorCode::kInvalidArgument, "encode stage: no scene");
  auto enc = sim::SimVisionLanguageEncoder::create(*scene, config);
  if (!enc) return enc.status();
  return std::make_unique<EncodeStage>(
      std::move(name), std::make_unique<sim::SimVisionLanguageEncoder>(std::move(*enc)),
      std::move(scene));
}

Expected<std::unique_ptr<DetectStage>> makeSimDetectStage(
    std::string name, const DetectStageConfig& config, std::shared_ptr<const sim::Scene> scene,
    const sim::SimDetectorConfig& sim_config) {
  if (!scene) return Status(ErrorCode::kInvalidArgument, "detect stage: no scene");
  auto det = sim::SimDetector::create(*scene, sim_config);
  if (!det) return det.status();
  return std::make_unique<DetectStage>(std::move(name), config,
                                       std::make_unique<sim::SimDetector>(std::move(*det)),
                                       std::move(scene));
}

Expected<std::unique_ptr<DecomposeStage>> makeSimDecomposeStage(
    std::string name, const DecomposeStageConfig& config, std::shared_ptr<const sim::Scene> scene,
    const sim::SimEncoderConfig& encoder) {
  if (!scene) return Status(ErrorCode::kInvalidArgument, "decompose stage: no scene");
  auto enc = sim::SimVisionLanguageEncoder::create(*scene, encoder);
  if (!enc) return enc.status();
  auto text = std::make_shared<sim::SimVisionLanguageEncoder>(std::move(*enc));
  return DecomposeStage::create(std::move(name), config, std::move(text), std::move(scene));
}

Expected<std::unique_ptr<ValidateStage>> makeSimValidateStage(
    std::string name, const ValidateStageConfig& config, std::shared_ptr<const sim::Scene> scene,
    const sim::SimValidatorConfig& sim_config) {
  if (!scene) return Status(ErrorCode::kInvalidArgument, "validate stage: no scene");
  auto v = sim::SimValidator::create(*scene, sim_config);
  if (!v) return v.status();
  return std::make_unique<ValidateStage>(std::move(name), config,
                                         std::make_unique<sim::SimValidator>(std::move(*v)),
                                         std::move(scene));
}

Status registerBuiltinStages(StageRegistry& registry) {
  for (Status s : {registerCoreStages(registry), registerSimStages(registry),
                   registerLanguageStages(registry), registerMissionStage(registry)}) {
    if (!s) return s;
  }
  return Status::ok();
}

}  // namespace divnav::graph
