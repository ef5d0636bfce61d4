#include "divnav/dataflow/stage.hpp"

#include <spdlog/spdlog.h>

#include "divnav/dataflow/topic_kind.hpp"
#include "divnav/runtime/host_clock.hpp"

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

namespace {
/// The first 5 events of a kind, then every 100th.
bool shouldLog(std::uint64_t n) { return n <= 5 || n % 100 == 0; }
}  // namespace

void Stage::reject(const std::string& what, const Status& why) {
  health_.addRejected(1);
  const std::uint64_t n = ++rejected_logged_;
  if (shouldLog(n)) {
    spdlog::warn("[{}] rejected {} (#{}): {}", name_, what, n, why.message());
  }
}

void Stage::lost(std::string_view what, std::uint64_t count) {
  if (count == 0) return;
  health_.addLost(count);
  const std::uint64_t n = ++lost_logged_;
  if (shouldLog(n)) {
    spdlog::error("[{}] {} {} lost before this stage took them (#{}; consumer too slow?)", name_,
                  count, what, n);
  }
}

void Stage::gaveUp(std::string_view what, std::string_view why) {
  health_.addLost(1);
  const std::uint64_t n = ++lost_logged_;
  if (shouldLog(n)) spdlog::warn("[{}] gave up {}: {} (#{})", name_, what, why, n);
}

bool Stage::noteInputAge(const MsgHeader& input, std::int64_t now_ns, std::string_view what) {
  if (input.source_stamp_ns == 0) return true;
  // From another host: its monotonic stamp means nothing here; the shared clock does.
  const bool remote = input.source_host != 0 && input.source_host != runtime::localHostId() &&
                      input.source_wall_ns != 0;
  const std::int64_t age =
      remote ? runtime::wallNowNs() - input.source_wall_ns : now_ns - input.source_stamp_ns;
  health_.recordInputAge(age);
  if (age <= maxInputAgeNs()) return true;
  health_.addStale(1);
  const std::uint64_t n = ++stale_logged_;
  if (shouldLog(n)) {
    spdlog::warn("[{}] {} of frame {} is {:.0f} ms old, over the {:.0f} ms bound (#{})", name_,
                 what, input.source_seq, age * 1e-6, maxInputAgeNs() * 1e-6, n);
  }
  return false;
}

Status connectStage(Stage& stage, Bus& bus) {
  bus.setSubscriber(&stage.wake(), &stage.health());
  Status s = stage.connect(bus);
  bus.setSubscriber(nullptr, nullptr);
  return s;
}

}  // namespace divnav::dataflow
