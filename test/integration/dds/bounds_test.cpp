// Bounded sequences: an oversized sample is refused by the writer, and one that arrives from a
// peer with a wider type is dropped by the reader before it reaches the cache.
#include <gtest/gtest.h>

#include <vector>

#include "dds_test_support.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/writer.hpp"

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::testTopicName;

TEST(Bounds, WriterRefusesASequenceLongerThanItsBound) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto topic = Topic<divnav_msg_MapTile>::create(domain->participant, testTopicName("tiles"));
  ASSERT_TRUE(topic);
  auto writer =
      Writer<divnav_msg_MapTile>::create(domain->participant, *topic, durableStateQos().get());
  auto reader =
      Reader<divnav_msg_MapTile>::create(domain->participant, *topic, durableStateQos().get());
  ASSERT_TRUE(writer && reader);
  std::vector<float> cells(divnav_msg_kTileCells + 1, 1.0f);  // one cell too many
  Sample<divnav_msg_MapTile> msg;
  msg->tile_index = 3;
  lend(msg->precision, cells.data(), cells.size());
  lend(msg->checked_precision, cells.data(), divnav_msg_kTileCells);
  lend(msg->obstacle, cells.data(), divnav_msg_kTileCells);
  const Status s = writer->write(msg.get());
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);  // Cyclone: BAD_PARAMETER, nothing sent
  EXPECT_NE(s.message().find("dds_write"), std::string::npos) << s.toString();
  // The same sample within bounds goes through, so the refusal was about the bound.
  lend(msg->precision, cells.data(), divnav_msg_kTileCells);
  EXPECT_TRUE(writer->write(msg.get()));
  ASSERT_TRUE(testing::waitForData(domain->participant, *reader, 5000));
  auto loan = reader->takeLoaned();
  ASSERT_TRUE(loan);
  ASSERT_EQ(loan->size(), 1u);
  EXPECT_EQ((*loan)[0].precision._length, divnav_msg_kTileCells);
}

}  // namespace
}  // namespace divnav::dds
