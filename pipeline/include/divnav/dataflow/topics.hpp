#pragma once
/// @file topics.hpp
/// The topic names of the graph (shared/docs/dataflow.md) and their kinds, one place for all
/// stages and bridges. DDS topic names are these with the "divnav/" prefix.

#include "divnav/dataflow/topic_kind.hpp"

namespace divnav::dataflow::topics {

struct TopicName {
  const char* name;
  TopicKind kind;
};

inline constexpr TopicName kObservation{"observation", TopicKind::kSensor};
/// The camera pose of every observation (steering without the images).
inline constexpr TopicName kPose{"pose", TopicKind::kSensor};
inline constexpr TopicName kPatchEmbeddings{"patch_embeddings", TopicKind::kSensor};
inline constexpr TopicName kCellMeasurements{"cell_measurements", TopicKind::kDurableStream};
inline constexpr TopicName kMapTiles{"map_tiles", TopicKind::kKeyedState};
inline constexpr TopicName kLayers{"exploration_layers", TopicKind::kState};
inline constexpr TopicName kQuerySet{"query_set", TopicKind::kState};
inline constexpr TopicName kSimilarity{"similarity_maps", TopicKind::kStream};
inline constexpr TopicName kCombined{"combined_map", TopicKind::kStream};
inline constexpr TopicName kCandidates{"candidates", TopicKind::kState};
inline constexpr TopicName kPath{"path", TopicKind::kState};
inline constexpr TopicName kAction{"action", TopicKind::kEvent};
inline constexpr TopicName kDetections{"detections", TopicKind::kSensor};
inline constexpr TopicName kInstruction{"instruction", TopicKind::kState};
inline constexpr TopicName kValidationRequest{"validation_request", TopicKind::kEvent};
inline constexpr TopicName kValidationResult{"validation_result", TopicKind::kEvent};
inline constexpr TopicName kMissionStatus{"mission_status", TopicKind::kState};
/// SIMULATION ONLY, read by the evaluation alone.
inline constexpr TopicName kGroundTruth{"sim_ground_truth", TopicKind::kState};

}  // namespace divnav::dataflow::topics
