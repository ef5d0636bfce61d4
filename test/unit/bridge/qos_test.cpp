// The bridge's QoS per topic kind, read back from the dds_qos_t it builds (no domain needed): the
// default presets, and with BridgeOptions::shared_memory_qos the settings Cyclone 0.10.2's iceoryx
// transport requires (KEEP_LAST, no deadline, transient-local history within iceoryx's 16).
#include <dds/dds.h>
#include <gtest/gtest.h>

#include "divnav/bridge/bridge.hpp"

namespace divnav::bridge {
namespace {

using dataflow::TopicKind;

struct Read {
  dds_history_kind_t history = DDS_HISTORY_KEEP_ALL;
  std::int32_t depth = 0;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  std::int32_t durable_depth = 0;
  dds_duration_t deadline = 0;
};

Read read(TopicKind kind, const BridgeOptions& o) {
  const dds::QosBuilder q = qosFor(kind, o);
  Read r;
  EXPECT_TRUE(dds_qget_history(q.get(), &r.history, &r.depth));
  EXPECT_TRUE(dds_qget_durability(q.get(), &r.durability));
  dds_duration_t delay = 0;
  dds_history_kind_t service_kind{};
  std::int32_t max_samples = 0, max_instances = 0, max_per_instance = 0;
  if (r.durability == DDS_DURABILITY_TRANSIENT_LOCAL) {
    EXPECT_TRUE(dds_qget_durability_service(q.get(), &delay, &service_kind, &r.durable_depth,
                                            &max_samples, &max_instances, &max_per_instance));
  }
  if (!dds_qget_deadline(q.get(), &r.deadline)) r.deadline = DDS_INFINITY;
  return r;
}

constexpr TopicKind kKinds[] = {TopicKind::kSensor,     TopicKind::kStream,
                                TopicKind::kEvent,      TopicKind::kDurableStream,
                                TopicKind::kKeyedState, TopicKind::kState};

TEST(BridgeQos, SharedMemoryQosIsWhatIceoryxAccepts) {
  BridgeOptions shm;
  shm.shared_memory_qos = true;
  for (TopicKind kind : kKinds) {
    const Read r = read(kind, shm);
    EXPECT_EQ(r.history, DDS_HISTORY_KEEP_LAST) << static_cast<int>(kind);
    EXPECT_EQ(r.deadline, DDS_INFINITY) << static_cast<int>(kind);
    EXPECT_EQ(r.durability, DDS_DURABILITY_TRANSIENT_LOCAL) << static_cast<int>(kind);
    EXPECT_LE(r.durable_depth, BridgeOptions::kShmDepth) << static_cast<int>(kind);
    EXPECT_EQ(r.depth, kind == TopicKind::kSensor ? 1 : BridgeOptions::kShmDepth)
        << static_cast<int>(kind);
  }
}

TEST(BridgeQos, SharedMemoryForSensorsOnlyLeavesTheOtherTopicsTheirOwnQos) {
  BridgeOptions shm;
  shm.shared_memory_qos = true;
  shm.shared_memory_sensors_only = true;
  const BridgeOptions udp;
  const Read sensor = read(TopicKind::kSensor, shm);
  EXPECT_TRUE(shm.sharedMemoryFor(TopicKind::kSensor));
  EXPECT_EQ(sensor.deadline, DDS_INFINITY);
  EXPECT_EQ(sensor.depth, 1);
  for (TopicKind kind : kKinds) {
    if (kind == TopicKind::kSensor) continue;
    EXPECT_FALSE(shm.sharedMemoryFor(kind)) << static_cast<int>(kind);
    const Read a = read(kind, shm), b = read(kind, udp);
    EXPECT_EQ(a.history, b.history) << static_cast<int>(kind);
    EXPECT_EQ(a.depth, b.depth) << static_cast<int>(kind);
    EXPECT_EQ(a.durable_depth, b.durable_depth) << static_cast<int>(kind);
    EXPECT_EQ(a.deadline, b.deadline) << static_cast<int>(kind);
  }
  // Without shared_memory_qos the flag alone changes nothing.
  BridgeOptions flag_only;
  flag_only.shared_memory_sensors_only = true;
  EXPECT_FALSE(flag_only.sharedMemoryFor(TopicKind::kSensor));
  EXPECT_EQ(read(TopicKind::kSensor, flag_only).deadline, DDS_MSECS(flag_only.sensor_deadline_ms));
}

TEST(BridgeQos, TheDefaultsKeepTheDeadlineKeepAllAndTheDurableDepth) {
  const BridgeOptions o;
  EXPECT_EQ(read(TopicKind::kSensor, o).deadline, DDS_MSECS(o.sensor_deadline_ms));
  EXPECT_EQ(read(TopicKind::kStream, o).history, DDS_HISTORY_KEEP_ALL);
  EXPECT_EQ(read(TopicKind::kEvent, o).history, DDS_HISTORY_KEEP_ALL);
  const Read durable = read(TopicKind::kDurableStream, o);
  EXPECT_EQ(durable.depth, o.durable_depth);
  EXPECT_EQ(durable.durable_depth, o.durable_depth);
}

}  // namespace
}  // namespace divnav::bridge
