#pragma once
/// @file msg_types.hpp
/// The DivNav topic types (idl/DivNav.idl) registered with TopicTraits, and their topic names.

#include "DivNav.h"
#include "divnav/dds/topic.hpp"

DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Observation);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Pose);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_PatchEmbeddings);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Detections);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_CellMeasurements);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_MapTile);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_ExplorationLayers);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_QuerySet);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_SimilarityMaps);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_CombinedMap);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Candidates);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Path);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_ValidationRequest);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_ValidationResult);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_StageHealth);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Action);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_Instruction);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_MissionStatus);
DIVNAV_DDS_TOPIC_TYPE(divnav_msg_SimGroundTruth);

namespace divnav::dds::topic_names {
inline constexpr const char* kObservation = "divnav/observation";
inline constexpr const char* kPose = "divnav/pose";
inline constexpr const char* kPatchEmbeddings = "divnav/patch_embeddings";
inline constexpr const char* kDetections = "divnav/detections";
inline constexpr const char* kCellMeasurements = "divnav/cell_measurements";
inline constexpr const char* kMapTiles = "divnav/map_tiles";
inline constexpr const char* kExplorationLayers = "divnav/exploration_layers";
inline constexpr const char* kQuerySet = "divnav/query_set";
inline constexpr const char* kSimilarityMaps = "divnav/similarity_maps";
inline constexpr const char* kCombinedMap = "divnav/combined_map";
inline constexpr const char* kCandidates = "divnav/candidates";
inline constexpr const char* kPath = "divnav/path";
inline constexpr const char* kValidationRequest = "divnav/validation_request";
inline constexpr const char* kValidationResult = "divnav/validation_result";
inline constexpr const char* kStageHealth = "divnav/stage_health";
}  // namespace divnav::dds::topic_names
