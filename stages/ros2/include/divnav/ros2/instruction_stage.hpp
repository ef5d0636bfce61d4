#pragma once
/// @file instruction_stage.hpp
/// Stage `ros2_instructions`: natural-language instructions from ROS 2 (std_msgs/String on
/// `rt/<topic>`, e.g. `ros2 topic pub --once /divnav/instruction std_msgs/String "data: ..."`)
/// into the pipeline's `instruction` topic (dataflow/instruction_msg.hpp), for the decompose
/// stage. Each accepted string gets the next query_id (first_query_id, then +1 per published
/// instruction). Refused, counted in the stage's health (`rejected`) and logged: an empty or
/// whitespace-only string, and one longer than the IDL bound (kMaxInstructionLength bytes).
/// The text is otherwise passed on as it is (the decompose stage sanitises it).
///
/// Config (every key optional):
///   topic: /divnav/instruction
///   scope: all | stated | primary      # InstructionMsg::scope (primary: the OneMap baseline)
///   first_query_id: 1
/// Reader: reliable, keep-last 16, volatile (matches `ros2 topic pub` and latched publishers).

#include <cstdint>
#include <memory>
#include <string>

#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/dds/participant_user.hpp"
#include "divnav/graph/stage_registry.hpp"

namespace divnav::ros2 {

struct InstructionConfig {
  std::string topic = "/divnav/instruction";
  QueryScope scope = QueryScope::kAll;
  std::uint64_t first_query_id = 1;
};

/// The longest instruction accepted, in bytes (idl/DivNav.idl kMaxInstructionLength).
std::size_t maxInstructionBytes() noexcept;

/// Parses the keys above (unknown keys, an empty topic, a scope not listed, first_query_id 0:
/// kInvalidArgument naming the key).
Expected<InstructionConfig> parseInstructionConfig(graph::ConfigFields& f);

class InstructionStage final : public dataflow::Stage, public dds::ParticipantUser {
 public:
  InstructionStage(std::string name, InstructionConfig config);
  ~InstructionStage() override;
  Status connect(dataflow::Bus& bus) override;
  Status useParticipant(const dds::Participant& participant) override;
  Status start() override;
  void tick(const dataflow::TickContext& ctx) override;

  /// Instructions published so far.
  std::uint64_t published() const noexcept { return published_; }
  /// The query_id the next instruction gets.
  std::uint64_t nextQueryId() const noexcept { return next_query_id_; }

 private:
  struct Reader;
  InstructionConfig config_;
  const dds::Participant* participant_ = nullptr;
  std::unique_ptr<Reader> reader_;
  dataflow::Publisher<dataflow::InstructionMsg> out_;
  std::uint64_t next_query_id_ = 1;
  std::uint64_t published_ = 0;
};

/// Registers `ros2_instructions`.
Status registerRos2InstructionStage(graph::StageRegistry& registry);

}  // namespace divnav::ros2
