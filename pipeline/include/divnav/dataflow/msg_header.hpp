#pragma once
/// @file msg_header.hpp
/// Carried by every dataflow message (mirrors idl Header): the source observation's stamp and
/// sequence number, for end-to-end latency and loss accounting anywhere downstream.

#include <cstdint>

#include "divnav/runtime/clock.hpp"

namespace divnav::dataflow {

struct MsgHeader {
  std::int64_t source_stamp_ns = 0;  ///< Sensor time of the observation this derives from.
  std::uint64_t source_seq = 0;      ///< Sequence number of that observation (0: none).
  std::uint64_t seq = 0;             ///< Set by Publisher::publish: +1 per message of the topic.
  std::int64_t publish_ns = 0;       ///< Set by Publisher::publish: CLOCK_MONOTONIC at publish.
  /// The query (instruction id) in force for that observation: the newest one the mission had
  /// issued when it decided the action that led to the frame (0: unknown, e.g. a robot camera).
  /// Stages released by input that use the query set wait for that query before they process
  /// the frame, so every stage sees a frame with the same query as in lockstep.
  std::uint64_t query_epoch = 0;
  /// Within query_epoch: how many times the mission had reset the search (no goal left, the
  /// searched map C starts empty again, as OneMap) when it decided that action. The map owner
  /// resets C before it fuses the first frame with a larger count.
  std::uint32_t search_epoch = 0;
  /// The host that first sent this observation's data over DDS (runtime::hostIdOf; 0: not yet
  /// sent, or not on a network) and source_stamp_ns on that host's CLOCK_REALTIME. A stage on
  /// another host takes the input's age from them (runtime/host_clock.hpp).
  std::uint64_t source_host = 0;
  std::int64_t source_wall_ns = 0;
};

using runtime::monotonicNowNs;  ///< CLOCK_MONOTONIC ns (runtime/clock.hpp).

}  // namespace divnav::dataflow
