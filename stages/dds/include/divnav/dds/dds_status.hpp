#pragma once
/// @file dds_status.hpp
/// The one place where Cyclone DDS return codes become divnav::Status (house style, errors).
/// Every other file of the DDS layer calls these helpers; none interprets dds_return_t itself.

#include <dds/dds.h>

#include <string_view>

#include "divnav/core/status.hpp"

namespace divnav::dds {

/// The project's error code for a Cyclone return code (< 0), kOk for >= 0:
///   BAD_PARAMETER, PRECONDITION_NOT_MET, INCONSISTENT_POLICY, IMMUTABLE_POLICY,
///   ILLEGAL_OPERATION, UNSUPPORTED, NOT_ENABLED -> kInvalidArgument (the caller asked for
///   something that cannot be done); TIMEOUT -> kTimeout; NO_DATA, ALREADY_DELETED,
///   OUT_OF_RESOURCES, NOT_ALLOWED_BY_SECURITY -> kUnavailable; ERROR and anything else ->
///   kInternal.
/// Thread safe (pure).
ErrorCode errorCodeFromDds(dds_return_t rc) noexcept;

/// ok for rc >= 0 (handles and counts are positive), else an error whose message names the failed
/// operation and Cyclone's own text: "dds_create_reader(topic 'Observation'): Bad Parameter".
/// Thread safe (pure).
Status statusFromDds(dds_return_t rc, std::string_view operation);

}  // namespace divnav::dds
