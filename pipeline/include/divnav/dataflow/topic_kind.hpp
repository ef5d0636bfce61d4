#pragma once
/// @file topic_kind.hpp
/// What a topic's samples mean, which decides its delivery in process and its DDS QoS (the
/// bridges in stages/ map a kind to reliability, durability and history; docs/architecture.md).

#include <cstdint>
#include <string_view>

namespace divnav::dataflow {

/// Over DDS every kind is transient-local: a reader that matches after a sample was written (at
/// start-up, discovery takes a few hundred ms; after a restart) still receives the newest one(s),
/// so the first frame or the first window of a query is never lost to discovery.
enum class TopicKind : std::uint8_t {
  kSensor,  ///< Newest matters (observations, embeddings, detections): reliable, keep last 1
            ///< (the newest for a late joiner).
  kStream,  ///< Every sample matters (map windows): reliable, keep all; a late joiner gets the
            ///< last few (BridgeOptions::stream_history).
  kDurableStream,  ///< Every sample matters across a consumer restart (cell measurements):
                   ///< reliable, transient-local, keep last `durable_depth`.
  kKeyedState,  ///< One current sample per key (map tiles): transient-local, keep last 1 per key.
  kState,       ///< One current sample (query set, layers, candidates, path, status):
                ///< transient-local, keep last 1: a late joiner gets the current value.
  kEvent,       ///< Requests and replies (validation, actions): reliable, keep all; a late
                ///< joiner gets the last few (stream_history).
};

std::string_view toString(TopicKind kind) noexcept;

}  // namespace divnav::dataflow
