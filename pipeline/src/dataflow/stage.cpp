#include "divnav/dataflow/stage.hpp"

#include <spdlog/spdlog.h>

#include "divnav/dataflow/topic_kind.hpp"

namespace divnav::dataflow {

std::string_view toString(TopicKind kind) noexcept {
  switch (kind) {
    case TopicKind::kSensor:
      return "sensor";
    case TopicKind::kStream:
      return "stream";
    case TopicKind::kDurableStream:
      return "durable-stream";
    case TopicKind::kKeyedState:
      return "keyed-state";
    case TopicKind::kState:
      return "state";
    case TopicKind::kEvent:
      return "event";
  }
  return "?";
}

void Stage::reject(const std::string& what, const Status& why) {
  health_.addRejected(1);
  const std::uint64_t n = ++rejected_logged_;
  if (n <= 5 || n % 100 == 0) {
    spdlog::warn("[{}] rejected {} (#{}): {}", name_, what, n, why.message());
  }
}

void Stage::lost(std::string_view what, std::uint64_t count) {
  if (count == 0) return;
  health_.addDropped(count);
  spdlog::error("[{}] {} {} lost before this stage took them (consumer too slow?)", name_, count,
                what);
}

}  // namespace divnav::dataflow
