#pragma once
/// @file participant.hpp
/// Domains and domain participants.

#include <dds/dds.h>

#include <string>

#include "divnav/core/status.hpp"
#include "divnav/dds/entity.hpp"

namespace divnav::dds {

/// A Cyclone domain created explicitly from XML (dds_create_domain). Tests use it to get an
/// isolated domain per run without touching CYCLONEDDS_URI. Deleting it deletes its participants.
class Domain : public Entity {
 public:
  Domain() = default;
  /// Creates domain `domain_id` configured by `config_xml` (inline XML, or "" for the defaults /
  /// CYCLONEDDS_URI). Fails with kInvalidArgument if the domain already exists in this process.
  static Expected<Domain> create(dds_domainid_t domain_id, const std::string& config_xml);
  dds_domainid_t id() const noexcept { return id_; }

 private:
  Domain(dds_entity_t handle, dds_domainid_t id) : Entity(handle), id_(id) {}
  dds_domainid_t id_ = 0;
};

/// A domain participant: the root of all readers, writers, topics and waitsets of one stage.
class Participant : public Entity {
 public:
  Participant() = default;
  /// Joins `domain_id` (DDS_DOMAIN_DEFAULT: the id from the Cyclone config). `qos` and `listener`
  /// may be null. Thread safe.
  static Expected<Participant> create(dds_domainid_t domain_id, const dds_qos_t* qos = nullptr,
                                      const dds_listener_t* listener = nullptr);

 private:
  explicit Participant(dds_entity_t handle) : Entity(handle) {}
};

}  // namespace divnav::dds
