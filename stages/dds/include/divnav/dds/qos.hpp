#pragma once
/// @file qos.hpp
/// A fluent builder over dds_qos_t, and the project's QoS presets (dds-notes.md sec. 3, 9).

#include <dds/dds.h>

#include <cstdint>
#include <memory>

namespace divnav::dds {

/// Owns a dds_qos_t. Each setter returns *this. A dds_qos_t is only read when an entity is created,
/// so one builder can create several entities. NOT thread safe.
class QosBuilder {
 public:
  QosBuilder();
  QosBuilder(const QosBuilder& other);
  QosBuilder& operator=(const QosBuilder& other);
  QosBuilder(QosBuilder&&) noexcept = default;
  QosBuilder& operator=(QosBuilder&&) noexcept = default;
  ~QosBuilder() = default;

  /// Reliable; a writer blocks at most max_blocking_ms when its history is full.
  QosBuilder& reliable(std::int64_t max_blocking_ms = 100);
  QosBuilder& bestEffort();
  QosBuilder& keepLast(std::int32_t depth);
  QosBuilder& keepAll();
  QosBuilder& volatileDurability();
  /// TRANSIENT_LOCAL: the writer keeps the last `depth` samples per instance for late joiners
  /// (the depth goes through the durability service policy, dds-notes.md sec. 3).
  QosBuilder& transientLocal(std::int32_t depth = 1);
  /// Writer promises / reader expects a sample per instance at least every period_ms (> 0).
  QosBuilder& deadline(std::int64_t period_ms);
  QosBuilder& livelinessAutomatic(std::int64_t lease_ms);
  QosBuilder& livelinessManualByTopic(std::int64_t lease_ms);
  QosBuilder& lifespan(std::int64_t lifespan_ms);
  /// Reader/writer cache limits; negative = unlimited.
  QosBuilder& resourceLimits(std::int32_t max_samples, std::int32_t max_instances,
                             std::int32_t max_samples_per_instance);
  /// false: unregistering an instance (writer gone) does not dispose it.
  QosBuilder& autodispose(bool autodispose_unregistered_instances);

  const dds_qos_t* get() const noexcept { return qos_.get(); }

 private:
  struct Deleter {
    void operator()(dds_qos_t* qos) const noexcept { dds_delete_qos(qos); }
  };
  std::unique_ptr<dds_qos_t, Deleter> qos_;
};

/// Latest-value sensor stream (Observation, PatchEmbeddings ...): reliable, KEEP_LAST 1, volatile.
QosBuilder streamQos();
/// Durable keyed state (MapTile): reliable, KEEP_LAST 1 per instance, TRANSIENT_LOCAL depth 1.
QosBuilder durableStateQos();
/// Input of a fixed-rate stage: streamQos() + deadline and AUTOMATIC liveliness (lease = 3 periods,
/// reader deadline = 2 periods as reliability-notes.md sec. 2 suggests on loaded 2-core machines).
QosBuilder monitoredInputQos(std::int64_t period_ms);
/// StageHealth: reliable, KEEP_LAST 1, TRANSIENT_LOCAL (a monitor that starts late sees every
/// stage).
QosBuilder healthQos();

}  // namespace divnav::dds
