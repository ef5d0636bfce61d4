#pragma once
/// @file query_inbox.hpp
/// The query sets a stage has received, applied frame by frame: the query in force for a frame
/// is the newest one whose id is at most the frame's header.query_epoch (msg_header.hpp). So a
/// stage released by input uses, for every frame, the query lockstep would have used, even when
/// the next query's set arrives before the frame (it is held back until a frame of its epoch).
/// On a timer (and in lockstep) the newest set applies at once, as it always did.
///
/// NOT thread safe: the stage's tick thread.

#include <cstdint>
#include <vector>

#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/topic.hpp"

namespace divnav::graph {

class QueryInbox {
 public:
  QueryInbox() { pending_.reserve(kMaxPending); }

  /// Takes every set from `in` (a queue subscription). Sets older than or equal to the applied
  /// one are dropped; more than kMaxPending waiting keeps the newest.
  void collect(dataflow::Subscription<dataflow::QuerySetMsg>& in);

  /// The set to apply before processing a frame with `epoch` (by_input) or now (timer): the
  /// newest pending set with id <= epoch (timer, or epoch 0 = not known: the newest), nullptr if
  /// none. What it returns is
  /// the applied one from then on: the caller applies it (or rejects it) and does not ask again.
  const dataflow::QuerySetMsg* next(std::uint64_t epoch, bool by_input);

  /// Released by input: the frame needs a query the stage has not received yet.
  bool waitingFor(std::uint64_t epoch) const noexcept { return epoch > newest_received_; }
  std::uint64_t appliedId() const noexcept { return applied_id_; }

 private:
  static constexpr std::size_t kMaxPending = 8;
  std::vector<dataflow::MessageRef<dataflow::QuerySetMsg>> pending_;  ///< Ascending ids.
  dataflow::MessageRef<dataflow::QuerySetMsg> applied_;
  std::uint64_t applied_id_ = 0;
  std::uint64_t newest_received_ = 0;
};

}  // namespace divnav::graph
