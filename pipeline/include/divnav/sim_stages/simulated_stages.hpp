#pragma once
/// @file simulated_stages.hpp
/// SIMULATION ONLY. The simulated variants of the perception and language stages, behind the
/// interfaces a real encoder, detector, text encoder and validator use (PatchEncoder, Detector,
/// TextEncoder, Validator): the stages themselves (pipeline/graph) know nothing of the simulator.
/// This library (divnav_sim_stages) also holds the simulator stage and the YAML factories of
/// every scene-backed stage; a robot build links divnav_graph without it.

#include <memory>
#include <string>

#include "divnav/core/status.hpp"
#include "divnav/graph/decompose_stage.hpp"
#include "divnav/graph/detect_stage.hpp"
#include "divnav/graph/encode_stage.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/graph/validate_stage.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/sim_detector.hpp"
#include "divnav/sim/sim_validator.hpp"
#include "divnav/sim/sim_vision_language_encoder.hpp"

namespace divnav::graph {

/// The encode stage with the simulated vision-language encoder over `scene` (kept alive by it).
Expected<std::unique_ptr<EncodeStage>> makeSimEncodeStage(std::string name,
                                                          std::shared_ptr<const sim::Scene> scene,
                                                          const sim::SimEncoderConfig& config);
/// The detect stage with the simulated detector over `scene` (its distance term gets each frame's
/// camera position through Detector::setCameraPosition).
Expected<std::unique_ptr<DetectStage>> makeSimDetectStage(std::string name,
                                                          const DetectStageConfig& config,
                                                          std::shared_ptr<const sim::Scene> scene,
                                                          const sim::SimDetectorConfig& sim);
/// The decompose stage with the simulated text encoder (the sim encoder's text side).
Expected<std::unique_ptr<DecomposeStage>> makeSimDecomposeStage(
    std::string name, const DecomposeStageConfig& config, std::shared_ptr<const sim::Scene> scene,
    const sim::SimEncoderConfig& encoder);
/// The validate stage with the simulated validator over `scene`.
Expected<std::unique_ptr<ValidateStage>> makeSimValidateStage(
    std::string name, const ValidateStageConfig& config, std::shared_ptr<const sim::Scene> scene,
    const sim::SimValidatorConfig& sim);

/// sim, encode, detect (keys in docs/simulator.md).
Status registerSimStages(StageRegistry& registry);
/// decompose (simulated text encoder), validate (backend sim | lvlm); keys in docs/language.md.
Status registerLanguageStages(StageRegistry& registry);
/// Every stage type of the project: the core stages, the mission, and the above.
Status registerBuiltinStages(StageRegistry& registry);

}  // namespace divnav::graph
