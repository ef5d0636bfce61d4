#include "divnav/dds/qos.hpp"

#include <new>

namespace divnav::dds {

QosBuilder::QosBuilder() : qos_(dds_create_qos()) {
  if (!qos_) throw std::bad_alloc();
}

QosBuilder::QosBuilder(const QosBuilder& other) : QosBuilder() {
  (void)dds_copy_qos(qos_.get(), other.qos_.get());
}

QosBuilder& QosBuilder::operator=(const QosBuilder& other) {
  if (this != &other) (void)dds_copy_qos(qos_.get(), other.qos_.get());
  return *this;
}

QosBuilder& QosBuilder::reliable(std::int64_t max_blocking_ms) {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(max_blocking_ms));
  return *this;
}

QosBuilder& QosBuilder::bestEffort() {
  dds_qset_reliability(qos_.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}

QosBuilder& QosBuilder::keepLast(std::int32_t depth) {
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

QosBuilder& QosBuilder::keepAll() {
  dds_qset_history(qos_.get(), DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}

QosBuilder& QosBuilder::volatileDurability() {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_VOLATILE);
  return *this;
}

QosBuilder& QosBuilder::transientLocal(std::int32_t depth) {
  dds_qset_durability(qos_.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_durability_service(qos_.get(), 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return *this;
}

QosBuilder& QosBuilder::deadline(std::int64_t period_ms) {
  dds_qset_deadline(qos_.get(), DDS_MSECS(period_ms));
  return *this;
}

QosBuilder& QosBuilder::livelinessAutomatic(std::int64_t lease_ms) {
  dds_qset_liveliness(qos_.get(), DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(lease_ms));
  return *this;
}

QosBuilder& QosBuilder::livelinessManualByTopic(std::int64_t lease_ms) {
  dds_qset_liveliness(qos_.get(), DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(lease_ms));
  return *this;
}

QosBuilder& QosBuilder::lifespan(std::int64_t lifespan_ms) {
  dds_qset_lifespan(qos_.get(), DDS_MSECS(lifespan_ms));
  return *this;
}

QosBuilder& QosBuilder::resourceLimits(std::int32_t max_samples, std::int32_t max_instances,
                                       std::int32_t max_samples_per_instance) {
  dds_qset_resource_limits(qos_.get(), max_samples, max_instances, max_samples_per_instance);
  return *this;
}

QosBuilder& QosBuilder::autodispose(bool autodispose_unregistered_instances) {
  dds_qset_writer_data_lifecycle(qos_.get(), autodispose_unregistered_instances);
  return *this;
}

QosBuilder streamQos() {
  QosBuilder qos;
  qos.reliable().keepLast(1).volatileDurability();
  return qos;
}

QosBuilder durableStateQos() {
  QosBuilder qos;
  qos.reliable(1000).keepLast(1).transientLocal(1).autodispose(false);
  return qos;
}

QosBuilder monitoredInputQos(std::int64_t period_ms) {
  QosBuilder qos = streamQos();
  qos.deadline(2 * period_ms).livelinessAutomatic(3 * period_ms);
  return qos;
}

QosBuilder healthQos() {
  QosBuilder qos;
  qos.reliable().keepLast(1).transientLocal(1);
  return qos;
}

}  // namespace divnav::dds
