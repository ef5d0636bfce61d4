#include "divnav/dds/dds_status.hpp"

#include <string>

namespace divnav::dds {

ErrorCode errorCodeFromDds(dds_return_t rc) noexcept {
  if (rc >= 0) return ErrorCode::kOk;
  switch (rc) {
    case DDS_RETCODE_BAD_PARAMETER:
    case DDS_RETCODE_PRECONDITION_NOT_MET:
    case DDS_RETCODE_INCONSISTENT_POLICY:
    case DDS_RETCODE_IMMUTABLE_POLICY:
    case DDS_RETCODE_ILLEGAL_OPERATION:
    case DDS_RETCODE_UNSUPPORTED:
    case DDS_RETCODE_NOT_ENABLED:
      return ErrorCode::kInvalidArgument;
    case DDS_RETCODE_TIMEOUT:
      return ErrorCode::kTimeout;
    case DDS_RETCODE_NO_DATA:
    case DDS_RETCODE_ALREADY_DELETED:
    case DDS_RETCODE_OUT_OF_RESOURCES:
    case DDS_RETCODE_NOT_ALLOWED_BY_SECURITY:
      return ErrorCode::kUnavailable;
    default:
      return ErrorCode::kInternal;
  }
}

Status statusFromDds(dds_return_t rc, std::string_view operation) {
  if (rc >= 0) return Status::ok();
  std::string message(operation);
  message += ": ";
  message += dds_strretcode(rc);
  message += " (dds_return_t ";
  message += std::to_string(rc);
  message += ')';
  return Status(errorCodeFromDds(rc), std::move(message));
}

}  // namespace divnav::dds
