#pragma once
/// @file entity.hpp
/// Move-only owner of one Cyclone DDS entity handle (participant, topic, reader, waitset ...).

#include <dds/dds.h>

#include <cstdint>
#include <utility>

#include "divnav/core/status.hpp"

namespace divnav::dds {

/// Owns a dds_entity_t: deletes it (and so all its children) on destruction. Deleting an entity
/// whose parent is already gone only returns an error inside Cyclone, so destruction order between
/// owners does not matter. Not copyable; moving transfers ownership and leaves the source empty.
/// NOT thread safe as an object; the underlying Cyclone calls are thread safe.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle > 0 ? handle : 0) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }

  dds_entity_t handle() const noexcept { return handle_; }
  bool valid() const noexcept { return handle_ > 0; }

  /// Deletes the entity now (errors ignored: the entity may already be gone with its parent).
  void reset() noexcept {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = 0;
  }
  /// Gives up ownership without deleting.
  dds_entity_t release() noexcept { return std::exchange(handle_, 0); }

  /// Which status changes trigger this entity's status condition (DDS_*_STATUS bits).
  Status setStatusMask(std::uint32_t mask) const;
  /// Reads and resets the triggered status bits in `mask`.
  Expected<std::uint32_t> takeStatus(std::uint32_t mask) const;

 protected:
  dds_entity_t handle_ = 0;
};

/// kInvalidArgument if `entity` is empty (a moved-from or default handle), else ok.
Status requireValid(const Entity& entity, const char* what);

}  // namespace divnav::dds
