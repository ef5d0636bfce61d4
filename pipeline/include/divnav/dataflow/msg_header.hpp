#pragma once
/// @file msg_header.hpp
/// Carried by every dataflow message (mirrors idl Header): the source observation's stamp and
/// sequence number, for end-to-end latency and loss accounting anywhere downstream.

#include <cstdint>

namespace divnav::dataflow {

struct MsgHeader {
  std::int64_t source_stamp_ns = 0;  ///< Sensor time of the observation this derives from.
  std::uint64_t source_seq = 0;      ///< Sequence number of that observation (0: none).
  std::uint64_t seq = 0;             ///< Set by Publisher::publish: +1 per message of the topic.
  std::int64_t publish_ns = 0;       ///< Set by Publisher::publish: CLOCK_MONOTONIC at publish.
};

/// CLOCK_MONOTONIC in nanoseconds (the same clock in every process of one host).
std::int64_t monotonicNowNs() noexcept;

}  // namespace divnav::dataflow
