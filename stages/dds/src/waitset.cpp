#include "divnav/dds/waitset.hpp"

#include "divnav/dds/dds_status.hpp"

namespace divnav::dds {

Expected<ReadCondition> ReadCondition::create(const Entity& reader, std::uint32_t mask) {
  if (Status s = requireValid(reader, "reader"); !s) return s;
  const dds_entity_t handle = dds_create_readcondition(reader.handle(), mask);
  if (handle < 0) return statusFromDds(handle, "dds_create_readcondition");
  return ReadCondition(handle);
}

Expected<GuardCondition> GuardCondition::create(const Participant& participant) {
  if (Status s = requireValid(participant, "participant"); !s) return s;
  const dds_entity_t handle = dds_create_guardcondition(participant.handle());
  if (handle < 0) return statusFromDds(handle, "dds_create_guardcondition");
  return GuardCondition(handle);
}

Status GuardCondition::set(bool triggered) const {
  return statusFromDds(dds_set_guardcondition(handle_, triggered), "dds_set_guardcondition");
}

Expected<bool> GuardCondition::take() const {
  bool triggered = false;
  if (Status s =
          statusFromDds(dds_take_guardcondition(handle_, &triggered), "dds_take_guardcondition");
      !s)
    return s;
  return triggered;
}

Expected<WaitSet> WaitSet::create(const Participant& participant) {
  if (Status s = requireValid(participant, "participant"); !s) return s;
  const dds_entity_t handle = dds_create_waitset(participant.handle());
  if (handle < 0) return statusFromDds(handle, "dds_create_waitset");
  return WaitSet(handle);
}

Status WaitSet::attach(const Entity& entity, dds_attach_t token) const {
  if (Status s = requireValid(entity, "entity to attach"); !s) return s;
  return statusFromDds(dds_waitset_attach(handle_, entity.handle(), token), "dds_waitset_attach");
}

Status WaitSet::detach(const Entity& entity) const {
  return statusFromDds(dds_waitset_detach(handle_, entity.handle()), "dds_waitset_detach");
}

Expected<std::size_t> WaitSet::wait(std::span<dds_attach_t> triggered,
                                    std::int64_t timeout_ns) const {
  const dds_return_t n = dds_waitset_wait(handle_, triggered.empty() ? nullptr : triggered.data(),
                                          triggered.size(), timeout_ns < 0 ? 0 : timeout_ns);
  if (n < 0) return statusFromDds(n, "dds_waitset_wait");
  return static_cast<std::size_t>(n);
}

}  // namespace divnav::dds
