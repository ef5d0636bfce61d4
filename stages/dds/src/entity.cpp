#include "divnav/dds/entity.hpp"

#include <string>

#include "divnav/dds/dds_status.hpp"

namespace divnav::dds {

Status Entity::setStatusMask(std::uint32_t mask) const {
  return statusFromDds(dds_set_status_mask(handle_, mask), "dds_set_status_mask");
}

Expected<std::uint32_t> Entity::takeStatus(std::uint32_t mask) const {
  std::uint32_t status = 0;
  const dds_return_t rc = dds_take_status(handle_, &status, mask);
  if (rc < 0) return statusFromDds(rc, "dds_take_status");
  return status;
}

Status requireValid(const Entity& entity, const char* what) {
  if (entity.valid()) return Status::ok();
  return Status(ErrorCode::kInvalidArgument,
                std::string(what) + " is empty (moved from or never created)");
}

}  // namespace divnav::dds
