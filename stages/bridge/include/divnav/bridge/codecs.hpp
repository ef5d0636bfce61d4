#pragma once
/// @file codecs.hpp
/// Dataflow message <-> IDL sample, one codec per topic type (idl/DivNav.idl, C types
/// divnav_msg_X). encode() lends the message's own buffers to the sample where the element types
/// agree (no copy; the sample is written before encode returns) and may write several samples
/// (CellMeasurements: chunks of at most kMaxChunkCells cells). decode() validates everything a
/// remote writer could get wrong (sizes that agree with each other, bounds, finite values, enum
/// ranges) and fills a message; a bad sample is an error that names the field, and `out` is then
/// unspecified (the bridge drops it). decode() returns false while a chunked message is
/// incomplete.
///
/// A codec object holds scratch state; one thread uses it (the producer thread for encode, the
/// bridge's receive thread for decode).

#include <cstdint>
#include <functional>
#include <vector>

#include "DivNav.h"
#include "divnav/core/status.hpp"
#include "divnav/dataflow/action_msg.hpp"
#include "divnav/dataflow/candidates_msg.hpp"
#include "divnav/dataflow/cell_measurements_msg.hpp"
#include "divnav/dataflow/detections_msg.hpp"
#include "divnav/dataflow/ground_truth_msg.hpp"
#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/layers_msg.hpp"
#include "divnav/dataflow/map_tile_msg.hpp"
#include "divnav/dataflow/map_window_msg.hpp"
#include "divnav/dataflow/mission_status_msg.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/path_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/validation_msgs.hpp"

namespace divnav::bridge {

template <typename Idl>
using SampleWriter = std::function<Status(const Idl&)>;

void toHeader(const dataflow::MsgHeader& in, divnav_msg_Header& out) noexcept;
void fromHeader(const divnav_msg_Header& in, dataflow::MsgHeader& out) noexcept;

/// A bounded IDL string as a vector element (C arrays cannot be vector elements; same layout).
struct TextSlot {
  divnav_msg_Text text;
};
struct NameSlot {
  divnav_msg_Name text;
};
static_assert(sizeof(TextSlot) == sizeof(divnav_msg_Text) &&
              sizeof(NameSlot) == sizeof(divnav_msg_Name));

/// Owned storage for a Decomposition sample (nested sequences point into it).
struct DecompositionScratch {
  std::vector<divnav_msg_DecomposedTarget> targets;
  std::vector<std::vector<TextSlot>> attributes;
  std::vector<TextSlot> query_set;
  std::vector<divnav_msg_DroppedTarget> dropped;
  std::vector<divnav_msg_RelationConstraint> relations;
  std::vector<std::vector<TextSlot>> related;
};
Status toDecomposition(const Decomposition& in, DecompositionScratch& scratch,
                       divnav_msg_Decomposition& out);
Status fromDecomposition(const divnav_msg_Decomposition& in, Decomposition& out);

#define DIVNAV_BRIDGE_CODEC_API(MsgT, IdlT)                      \
  using Msg = MsgT;                                              \
  using Idl = IdlT;                                              \
  Status encode(const Msg& msg, const SampleWriter<Idl>& write); \
  Expected<bool> decode(const Idl& sample, Msg& out)

class ObservationCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::ObservationMsg, divnav_msg_Observation);

 private:
  Idl s_{};
};

class PoseCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::PoseMsg, divnav_msg_Pose);

 private:
  Idl s_{};
};

class PatchEmbeddingsCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::PatchEmbeddingsMsg, divnav_msg_PatchEmbeddings);

 private:
  Idl s_{};
};

/// Chunks of <= chunk_cells (<= kMaxChunkCells) cells; the receiver reassembles the frame.
class CellMeasurementsCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::CellMeasurementsMsg, divnav_msg_CellMeasurements);
  explicit CellMeasurementsCodec(std::uint32_t chunk_cells = divnav_msg_kMaxChunkCells)
      : chunk_cells_(chunk_cells == 0 || chunk_cells > divnav_msg_kMaxChunkCells
                         ? divnav_msg_kMaxChunkCells
                         : chunk_cells) {}
  /// Frames dropped because a chunk was missing or out of order (receive side).
  std::uint64_t incompleteFrames() const noexcept { return incomplete_; }

 private:
  Idl s_{};
  std::uint32_t chunk_cells_;
  // Reassembly state.
  bool assembling_ = false;
  std::uint32_t next_chunk_ = 0;
  std::uint32_t chunk_count_ = 0;
  std::uint64_t frame_seq_ = 0;
  std::uint64_t frame_source_seq_ = 0;
  std::uint64_t incomplete_ = 0;
};

class MapTileCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::MapTileMsg, divnav_msg_MapTile);

 private:
  Idl s_{};
};

/// Exploration layers go on the wire as PACK_BITS (8 cells a byte, least significant bit first:
/// 8x fewer bytes than one byte a cell, 225 kB instead of 1.8 MB at 600 x 600); PACK_BYTES is
/// accepted too (older recordings). Strict both ways: a value other than 0/1 is refused, and so
/// are set bits past the last cell.
class LayersCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::LayersMsg, divnav_msg_ExplorationLayers);

 private:
  Idl s_{};
  std::vector<std::uint8_t> bits_[5];  ///< The packed layers being sent (reused).
};

class QuerySetCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::QuerySetMsg, divnav_msg_QuerySet);

 private:
  Idl s_{};
  std::vector<TextSlot> texts_;
  std::vector<divnav_msg_TargetKind> kinds_;
  std::vector<NameSlot> relations_;
  std::vector<TextSlot> relation_texts_;
  DecompositionScratch decomposition_;
};

/// S_i windows (similarity_maps).
class SimilarityCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::MapWindowMsg, divnav_msg_SimilarityMaps);

 private:
  Idl s_{};
};

/// S_comb windows (combined_map): one layer, with the satisfaction evidence (the similarity
/// maps carry none: decoded, their evidence is not valid).
class CombinedCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::MapWindowMsg, divnav_msg_CombinedMap);

 private:
  Idl s_{};
  std::vector<divnav_msg_TextPeak> evidence_texts_;
};

class CandidatesCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::CandidatesMsg, divnav_msg_Candidates);

 private:
  Idl s_{};
  std::vector<divnav_msg_Candidate> items_;
};

class PathCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::PathMsg, divnav_msg_Path);

 private:
  Idl s_{};
  std::vector<divnav_msg_PathPoint> points_;
};

class ActionCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::ActionMsg, divnav_msg_Action);

 private:
  Idl s_{};
};

class DetectionsCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::DetectionsMsg, divnav_msg_Detections);

 private:
  Idl s_{};
  std::vector<divnav_msg_Detection> items_;
};

class InstructionCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::InstructionMsg, divnav_msg_Instruction);

 private:
  Idl s_{};
};

class ValidationRequestCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::ValidationRequestMsg, divnav_msg_ValidationRequest);

 private:
  Idl s_{};
  DecompositionScratch decomposition_;
};

class ValidationResultCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::ValidationResultMsg, divnav_msg_ValidationResult);

 private:
  Idl s_{};
};

class MissionStatusCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::MissionStatusMsg, divnav_msg_MissionStatus);

 private:
  Idl s_{};
};

/// SIMULATION ONLY topic.
class GroundTruthCodec {
 public:
  DIVNAV_BRIDGE_CODEC_API(dataflow::GroundTruthMsg, divnav_msg_SimGroundTruth);

 private:
  Idl s_{};
  std::vector<divnav_msg_SimTarget> targets_;
};

#undef DIVNAV_BRIDGE_CODEC_API

}  // namespace divnav::bridge
