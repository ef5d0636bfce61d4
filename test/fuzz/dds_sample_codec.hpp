#pragma once
// The topic types of idl/DivNav.idl as the DDS fuzz target and its seed writer see them: one entry
// per type, in a fixed order (the first input byte picks one), each with its topic descriptor and
// the bridge codec that decodes it (StageHealth: the health monitor's conversion).
#include <cstdint>
#include <string>

#include "DivNav.h"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/health_monitor.hpp"

namespace divnav::fuzz {

/// Cyclone's classic CDR (the IDL's @final structs): CDR_ENC_VERSION_1 in ddsi/q_protocol.h.
inline constexpr std::uint32_t kXcdr1 = 1;

/// StageHealth has no bridge codec: the health monitor reads the sample directly.
struct HealthDecoder {
  using Idl = divnav_msg_StageHealth;
  using Msg = runtime::StageHealthSnapshot;
  Expected<bool> decode(const Idl& sample, Msg& out) {
    out = dds::fromHealthMessage(sample);
    name = std::string(sample.stage) + "/" + std::string(sample.process);
    return true;
  }
  std::string name;
};

/// Calls f.template operator()<Codec>(descriptor, "name") for the topic type `index` (mod count).
inline constexpr int kTopicTypes = 19;
template <typename F>
void withTopicType(int index, F&& f) {
  switch (index % kTopicTypes) {
    case 0:
      f.template operator()<bridge::ObservationCodec>(divnav_msg_Observation_desc, "Observation");
      break;
    case 1:
      f.template operator()<bridge::PoseCodec>(divnav_msg_Pose_desc, "Pose");
      break;
    case 2:
      f.template operator()<bridge::PatchEmbeddingsCodec>(divnav_msg_PatchEmbeddings_desc,
                                                          "PatchEmbeddings");
      break;
    case 3:
      f.template operator()<bridge::CellMeasurementsCodec>(divnav_msg_CellMeasurements_desc,
                                                           "CellMeasurements");
      break;
    case 4:
      f.template operator()<bridge::MapTileCodec>(divnav_msg_MapTile_desc, "MapTile");
      break;
    case 5:
      f.template operator()<bridge::LayersCodec>(divnav_msg_ExplorationLayers_desc,
                                                 "ExplorationLayers");
      break;
    case 6:
      f.template operator()<bridge::QuerySetCodec>(divnav_msg_QuerySet_desc, "QuerySet");
      break;
    case 7:
      f.template operator()<bridge::SimilarityCodec>(divnav_msg_SimilarityMaps_desc,
                                                     "SimilarityMaps");
      break;
    case 8:
      f.template operator()<bridge::CombinedCodec>(divnav_msg_CombinedMap_desc, "CombinedMap");
      break;
    case 9:
      f.template operator()<bridge::CandidatesCodec>(divnav_msg_Candidates_desc, "Candidates");
      break;
    case 10:
      f.template operator()<bridge::PathCodec>(divnav_msg_Path_desc, "Path");
      break;
    case 11:
      f.template operator()<bridge::ActionCodec>(divnav_msg_Action_desc, "Action");
      break;
    case 12:
      f.template operator()<bridge::DetectionsCodec>(divnav_msg_Detections_desc, "Detections");
      break;
    case 13:
      f.template operator()<bridge::InstructionCodec>(divnav_msg_Instruction_desc, "Instruction");
      break;
    case 14:
      f.template operator()<bridge::ValidationRequestCodec>(divnav_msg_ValidationRequest_desc,
                                                            "ValidationRequest");
      break;
    case 15:
      f.template operator()<bridge::ValidationResultCodec>(divnav_msg_ValidationResult_desc,
                                                           "ValidationResult");
      break;
    case 16:
      f.template operator()<bridge::MissionStatusCodec>(divnav_msg_MissionStatus_desc,
                                                        "MissionStatus");
      break;
    case 17:
      f.template operator()<bridge::GroundTruthCodec>(divnav_msg_SimGroundTruth_desc,
                                                      "SimGroundTruth");
      break;
    default:
      f.template operator()<HealthDecoder>(divnav_msg_StageHealth_desc, "StageHealth");
      break;
  }
}

}  // namespace divnav::fuzz
