// Tests with a peer process on UDP loopback: the test binary re-runs itself with
// DIVNAV_DDS_CHILD_ROLE set, and ChildRole.Run plays that role (it is skipped in normal runs).
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <vector>

#include "BoundTest.h"
#include "dds_test_support.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/writer.hpp"

// The Wide test type under the Narrow wire name: what a peer with a wider bound would send.
struct WideAsNarrow : divnav_test_Wide {};
template <>
struct divnav::dds::TopicTraits<WideAsNarrow> {
  static const dds_topic_descriptor_t* descriptor() noexcept {
    static const dds_topic_descriptor_t renamed = {
        divnav_test_Wide_desc.m_size,       divnav_test_Wide_desc.m_align,
        divnav_test_Wide_desc.m_flagset,    divnav_test_Wide_desc.m_nkeys,
        divnav_test_Narrow_desc.m_typename, divnav_test_Wide_desc.m_keys,
        divnav_test_Wide_desc.m_nops,       divnav_test_Wide_desc.m_ops,
        divnav_test_Wide_desc.m_meta,       divnav_test_Wide_desc.type_information,
        divnav_test_Wide_desc.type_mapping, divnav_test_Wide_desc.restrict_data_representation};
    return &renamed;
  }
};
DIVNAV_DDS_TOPIC_TYPE(divnav_test_Narrow);

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::testTopicName;
using testing::waitFor;
using testing::waitForData;

constexpr std::int64_t kChildTimeoutMs = 30'000;

std::map<std::string, std::string> childEnv(const std::string& role) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return {{"DIVNAV_DDS_CHILD_ROLE", role},
          {"DIVNAV_DDS_TOPIC_SUFFIX", std::string(info->test_suite_name()) + "_" + info->name()}};
}

template <typename W, typename R>
bool waitMatched(const W& writer, const R& reader, std::int64_t timeout_ms) {
  return waitFor(
      [&] {
        auto w = writer.publicationMatched();
        auto r = reader.subscriptionMatched();
        return w && r && w->current_count >= 1 && r->current_count >= 1;
      },
      timeout_ms);
}

Sample<divnav_msg_StageHealth> marker(const char* name, std::uint64_t ticks) {
  Sample<divnav_msg_StageHealth> msg;
  std::snprintf(msg->stage, sizeof(msg->stage), "%s", name);
  msg->ticks = ticks;
  return msg;
}

// ---- child roles --------------------------------------------------------------------------------

void echoObservations(testing::TestDomain& d) {
  auto in_topic = Topic<divnav_msg_Observation>::create(d.participant, testTopicName("obs_in"));
  auto out_topic = Topic<divnav_msg_Observation>::create(d.participant, testTopicName("obs_out"));
  ASSERT_TRUE(in_topic && out_topic);
  auto reader = Reader<divnav_msg_Observation>::create(d.participant, *in_topic, streamQos().get());
  auto writer =
      Writer<divnav_msg_Observation>::create(d.participant, *out_topic, streamQos().get());
  ASSERT_TRUE(reader && writer);
  Sample<divnav_msg_Observation> msg;
  int echoed = 0;
  while (echoed < 3) {
    ASSERT_TRUE(waitForData(d.participant, *reader, 20'000)) << "no observation from the parent";
    dds_sample_info_t info{};
    auto got = reader->takeNext(msg, info);
    ASSERT_TRUE(got);
    if (!*got) continue;
    ASSERT_TRUE(writer->write(msg.get()));
    ++echoed;
  }
  ASSERT_TRUE(writer->waitForAcks(10'000));
}

void writeTilesThenWait(testing::TestDomain& d) {
  auto tiles = Topic<divnav_msg_MapTile>::create(d.participant, testTopicName("tiles"));
  auto done = Topic<divnav_msg_StageHealth>::create(d.participant, testTopicName("done"));
  auto ack = Topic<divnav_msg_StageHealth>::create(d.participant, testTopicName("ack"));
  ASSERT_TRUE(tiles && done && ack);
  auto writer = Writer<divnav_msg_MapTile>::create(d.participant, *tiles, durableStateQos().get());
  auto done_writer =
      Writer<divnav_msg_StageHealth>::create(d.participant, *done, healthQos().get());
  auto ack_reader = Reader<divnav_msg_StageHealth>::create(d.participant, *ack, healthQos().get());
  ASSERT_TRUE(writer && done_writer && ack_reader);
  std::vector<float> storage(256 * 3);
  for (std::uint64_t version = 1; version <= 3; ++version) {
    for (std::uint32_t tile = 0; tile < 20; ++tile) {
      std::fill(storage.begin(), storage.end(), static_cast<float>(version * 100 + tile));
      Sample<divnav_msg_MapTile> msg;
      msg->tile_index = tile;
      msg->version = version;
      lend(msg->precision, storage.data(), 256);
      lend(msg->checked_precision, storage.data() + 256, 256);
      lend(msg->obstacle, storage.data() + 512, 256);
      ASSERT_TRUE(writer->write(msg.get()));
    }
  }
  ASSERT_TRUE(done_writer->write(marker("tiles_written", 1).get()));
  // Stay alive (TRANSIENT_LOCAL history lives in the writer) until the parent has read.
  ASSERT_TRUE(waitForData(d.participant, *ack_reader, 20'000)) << "parent never acknowledged";
}

void writeWideSamples(testing::TestDomain& d) {
  auto topic = Topic<WideAsNarrow>::create(d.participant, testTopicName("bounded"));
  auto ack = Topic<divnav_msg_StageHealth>::create(d.participant, testTopicName("ack"));
  ASSERT_TRUE(topic && ack);
  QosBuilder qos;
  qos.reliable().keepAll();
  auto writer = Writer<WideAsNarrow>::create(d.participant, *topic, qos.get());
  auto ack_reader = Reader<divnav_msg_StageHealth>::create(d.participant, *ack, healthQos().get());
  ASSERT_TRUE(writer && ack_reader);
  ASSERT_TRUE(waitFor(
      [&] {
        auto m = writer->publicationMatched();
        return m && m->current_count >= 1;
      },
      20'000));
  float values[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  const std::uint32_t lengths[3] = {4, 8, 3};  // 8 exceeds the reader's bound of 4
  for (std::uint32_t seq = 1; seq <= 3; ++seq) {
    Sample<WideAsNarrow> msg;
    msg->seq = seq;
    lend(msg->values, values, lengths[seq - 1]);
    ASSERT_TRUE(writer->write(msg.get()));
  }
  ASSERT_TRUE(writer->waitForAcks(10'000));
  ASSERT_TRUE(waitForData(d.participant, *ack_reader, 20'000)) << "parent never acknowledged";
}

TEST(ChildRole, Run) {
  const std::string role = testing::childRole();
  if (role.empty()) GTEST_SKIP() << "only runs as the peer process of a two-process test";
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  if (role == "echo") {
    echoObservations(*domain);
  } else if (role == "tiles") {
    writeTilesThenWait(*domain);
  } else if (role == "wide") {
    writeWideSamples(*domain);
  } else {
    FAIL() << "unknown role " << role;
  }
}

// ---- parents ------------------------------------------------------------------------------------

TEST(TwoProcess, ObservationsMakeTheRoundTripOverUdpLoopback) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto in_topic =
      Topic<divnav_msg_Observation>::create(domain->participant, testTopicName("obs_in"));
  auto out_topic =
      Topic<divnav_msg_Observation>::create(domain->participant, testTopicName("obs_out"));
  ASSERT_TRUE(in_topic && out_topic);
  auto writer =
      Writer<divnav_msg_Observation>::create(domain->participant, *in_topic, streamQos().get());
  auto reader =
      Reader<divnav_msg_Observation>::create(domain->participant, *out_topic, streamQos().get());
  ASSERT_TRUE(writer && reader);
  const int child = testing::spawnChildTest("ChildRole.Run", childEnv("echo"));
  ASSERT_GT(child, 0);
  ASSERT_TRUE(waitMatched(*writer, *reader, 20'000)) << "the peer process was never discovered";
  Sample<divnav_msg_Observation> in;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    Sample<divnav_msg_Observation> msg;
    testing::ObservationBuffers buffers;
    testing::fillObservation(msg, buffers, 640, 480, seed);
    ASSERT_TRUE(writer->write(msg.get()));
    ASSERT_TRUE(waitForData(domain->participant, *reader, 10'000)) << "no echo of frame " << seed;
    dds_sample_info_t info{};
    auto got = reader->takeNext(in, info);
    ASSERT_TRUE(got && *got);
    EXPECT_TRUE(testing::observationMatches(in.get(), 640, 480, seed));
  }
  EXPECT_EQ(testing::waitChild(child, kChildTimeoutMs), 0);
}

TEST(TwoProcess, LateJoinerGetsTheLatestTilesFromAnotherProcess) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto done = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("done"));
  auto ack = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("ack"));
  ASSERT_TRUE(done && ack);
  auto done_reader =
      Reader<divnav_msg_StageHealth>::create(domain->participant, *done, healthQos().get());
  auto ack_writer =
      Writer<divnav_msg_StageHealth>::create(domain->participant, *ack, healthQos().get());
  ASSERT_TRUE(done_reader && ack_writer);
  const int child = testing::spawnChildTest("ChildRole.Run", childEnv("tiles"));
  ASSERT_GT(child, 0);
  ASSERT_TRUE(waitForData(domain->participant, *done_reader, 20'000)) << "peer wrote no tiles";
  // Only now does this process subscribe to the tiles.
  auto tiles = Topic<divnav_msg_MapTile>::create(domain->participant, testTopicName("tiles"));
  ASSERT_TRUE(tiles);
  auto reader =
      Reader<divnav_msg_MapTile>::create(domain->participant, *tiles, durableStateQos().get());
  ASSERT_TRUE(reader);
  std::map<std::uint32_t, std::uint64_t> latest;
  std::size_t received = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        auto loan = reader->takeLoaned();
        if (!loan) return false;
        for (std::size_t i = 0; i < loan->size(); ++i) {
          if (!loan->validData(i)) continue;
          const auto& t = (*loan)[i];
          latest[t.tile_index] = t.version;
          EXPECT_EQ(t.precision._buffer[0], static_cast<float>(t.version * 100 + t.tile_index));
          ++received;
        }
        return latest.size() == 20;
      },
      10'000));
  EXPECT_EQ(received, 20u) << "one sample per tile: only the latest version is kept";
  for (const auto& [tile, version] : latest) EXPECT_EQ(version, 3u) << "tile " << tile;
  ASSERT_TRUE(ack_writer->write(marker("ack", 1).get()));
  EXPECT_EQ(testing::waitChild(child, kChildTimeoutMs), 0);
}

TEST(TwoProcess, ReaderDropsASampleLongerThanItsBound) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto topic = Topic<divnav_test_Narrow>::create(domain->participant, testTopicName("bounded"));
  auto ack = Topic<divnav_msg_StageHealth>::create(domain->participant, testTopicName("ack"));
  ASSERT_TRUE(topic && ack);
  QosBuilder qos;
  qos.reliable().keepAll();
  auto reader = Reader<divnav_test_Narrow>::create(domain->participant, *topic, qos.get());
  auto ack_writer =
      Writer<divnav_msg_StageHealth>::create(domain->participant, *ack, healthQos().get());
  ASSERT_TRUE(reader && ack_writer);
  const int child = testing::spawnChildTest("ChildRole.Run", childEnv("wide"));
  ASSERT_GT(child, 0);
  std::vector<std::uint32_t> seqs;
  std::vector<std::uint32_t> lengths;
  Sample<divnav_test_Narrow> in;
  // seq 3 comes after the oversized seq 2 on a reliable, ordered stream: once it is here, seq 2
  // would have been delivered too had it been accepted.
  ASSERT_TRUE(waitFor(
      [&] {
        dds_sample_info_t info{};
        for (;;) {
          auto got = reader->takeNext(in, info);
          if (!got || !*got) break;
          seqs.push_back(in->seq);
          lengths.push_back(in->values._length);
        }
        return !seqs.empty() && seqs.back() == 3;
      },
      20'000));
  EXPECT_EQ(seqs, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(lengths, (std::vector<std::uint32_t>{4, 3}));
  ASSERT_TRUE(ack_writer->write(marker("ack", 1).get()));
  EXPECT_EQ(testing::waitChild(child, kChildTimeoutMs), 0);
}

}  // namespace
}  // namespace divnav::dds
