#pragma once
/// @file topic_kind.hpp
/// What a topic's samples mean, which decides its delivery in process and its DDS QoS (the
/// bridges in stages/ map a kind to reliability, durability and history; docs/architecture.md).

#include <cstdint>
#include <string_view>

namespace divnav::dataflow {

enum class TopicKind : std::uint8_t {
  kSensor,  ///< Newest matters (observations, embeddings, detections): reliable, volatile,
            ///< keep last 1.
  kStream,  ///< Every sample matters while both ends are up (map windows): reliable, keep all.
  kDurableStream,  ///< Every sample matters across a consumer restart (cell measurements):
                   ///< reliable, transient-local, keep last `durable_depth`.
  kKeyedState,  ///< One current sample per key (map tiles): transient-local, keep last 1 per key.
  kState,       ///< One current sample (query set, layers, candidates, path, status):
                ///< transient-local, keep last 1: a late joiner gets the current value.
  kEvent,       ///< Requests and replies (instructions, validation, actions): reliable, keep all.
};

std::string_view toString(TopicKind kind) noexcept;

}  // namespace divnav::dataflow
