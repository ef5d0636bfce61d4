#pragma once
/// @file waitset.hpp
/// Waitsets and the conditions attached to them (read, guard, and entity status conditions).

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>
#include <span>

#include "divnav/core/status.hpp"
#include "divnav/dds/entity.hpp"
#include "divnav/dds/participant.hpp"

namespace divnav::dds {

/// Triggers while its reader holds samples matching a state mask (default: not yet read).
class ReadCondition : public Entity {
 public:
  ReadCondition() = default;
  static Expected<ReadCondition> create(const Entity& reader,
                                        std::uint32_t mask = DDS_NOT_READ_SAMPLE_STATE |
                                                             DDS_ANY_VIEW_STATE |
                                                             DDS_ANY_INSTANCE_STATE);

 private:
  explicit ReadCondition(dds_entity_t handle) : Entity(handle) {}
};

/// Triggered by hand, e.g. from a signal-watching thread to wake a stage for shutdown.
/// set() is thread safe (not async-signal-safe: signal handlers only set a flag).
class GuardCondition : public Entity {
 public:
  GuardCondition() = default;
  static Expected<GuardCondition> create(const Participant& participant);
  Status set(bool triggered) const;
  /// Reads and clears the trigger.
  Expected<bool> take() const;

 private:
  explicit GuardCondition(dds_entity_t handle) : Entity(handle) {}
};

/// A waitset. Attach readers (with a status mask: their status condition), read conditions or guard
/// conditions, each with a token that wait() reports when it triggers. One thread waits on it.
class WaitSet : public Entity {
 public:
  WaitSet() = default;
  static Expected<WaitSet> create(const Participant& participant);

  Status attach(const Entity& entity, dds_attach_t token) const;
  Status detach(const Entity& entity) const;
  /// Blocks up to timeout_ns (relative: Cyclone's absolute variant uses the wall clock) until an
  /// attached condition triggers. Fills `triggered` with up to its size tokens and returns how many
  /// conditions triggered (may exceed triggered.size()); 0 on timeout.
  Expected<std::size_t> wait(std::span<dds_attach_t> triggered, std::int64_t timeout_ns) const;

 private:
  explicit WaitSet(dds_entity_t handle) : Entity(handle) {}
};

}  // namespace divnav::dds
