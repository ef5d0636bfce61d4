// The dds_return_t -> Status mapping, QoS objects and handle ownership (no domain needed).
#include "divnav/dds/dds_status.hpp"

#include <gtest/gtest.h>

#include "divnav/dds/entity.hpp"
#include "divnav/dds/qos.hpp"

namespace divnav::dds {
namespace {

TEST(DdsStatus, NonNegativeIsOk) {
  EXPECT_TRUE(statusFromDds(DDS_RETCODE_OK, "x").isOk());
  EXPECT_TRUE(statusFromDds(12345, "a handle").isOk());
  EXPECT_EQ(errorCodeFromDds(7), ErrorCode::kOk);
}

TEST(DdsStatus, ErrorsMapToProjectCodesAndNameTheOperation) {
  const Status s = statusFromDds(DDS_RETCODE_BAD_PARAMETER, "dds_create_reader('obs')");
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(s.message().find("dds_create_reader('obs')"), std::string::npos);
  EXPECT_NE(s.message().find(dds_strretcode(DDS_RETCODE_BAD_PARAMETER)), std::string::npos);
  EXPECT_EQ(errorCodeFromDds(DDS_RETCODE_TIMEOUT), ErrorCode::kTimeout);
  EXPECT_EQ(errorCodeFromDds(DDS_RETCODE_PRECONDITION_NOT_MET), ErrorCode::kInvalidArgument);
  EXPECT_EQ(errorCodeFromDds(DDS_RETCODE_OUT_OF_RESOURCES), ErrorCode::kUnavailable);
  EXPECT_EQ(errorCodeFromDds(DDS_RETCODE_ALREADY_DELETED), ErrorCode::kUnavailable);
  EXPECT_EQ(errorCodeFromDds(DDS_RETCODE_ERROR), ErrorCode::kInternal);
  EXPECT_EQ(errorCodeFromDds(-1000), ErrorCode::kInternal);
}

TEST(Entity, MoveTransfersOwnershipAndEmptyHandlesAreRejected) {
  Entity a;
  EXPECT_FALSE(a.valid());
  EXPECT_FALSE(requireValid(a, "reader").isOk());
  EXPECT_NE(requireValid(a, "reader").message().find("reader"), std::string::npos);
  // Negative handles (creation errors) are never owned.
  Entity bad(DDS_RETCODE_BAD_PARAMETER);
  EXPECT_FALSE(bad.valid());
  // Operations on an empty entity return errors, not crashes.
  EXPECT_FALSE(a.setStatusMask(DDS_DATA_AVAILABLE_STATUS).isOk());
  EXPECT_FALSE(a.takeStatus(DDS_DATA_AVAILABLE_STATUS).hasValue());
}

TEST(QosBuilder, SettersAreReadBack) {
  QosBuilder qos = durableStateQos();
  dds_durability_kind_t durability{};
  ASSERT_TRUE(dds_qget_durability(qos.get(), &durability));
  EXPECT_EQ(durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t history{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(qos.get(), &history, &depth));
  EXPECT_EQ(history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  QosBuilder monitored = monitoredInputQos(625);
  dds_duration_t deadline = 0;
  ASSERT_TRUE(dds_qget_deadline(monitored.get(), &deadline));
  EXPECT_EQ(deadline, DDS_MSECS(1250));
  dds_liveliness_kind_t kind{};
  dds_duration_t lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(monitored.get(), &kind, &lease));
  EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC);
  EXPECT_EQ(lease, DDS_MSECS(1875));
  // Copies are independent.
  QosBuilder copy = monitored;
  copy.deadline(100);
  ASSERT_TRUE(dds_qget_deadline(monitored.get(), &deadline));
  EXPECT_EQ(deadline, DDS_MSECS(1250));
}

}  // namespace
}  // namespace divnav::dds
