// Writer -> reader round trips of several topic types in one process (Cyclone's local delivery
// still serialises and checks each sample against its type).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "dds_test_support.hpp"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/qos.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/topic.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/map/half_float.hpp"

namespace divnav::dds {
namespace {

using testing::joinTestDomain;
using testing::testTopicName;
using testing::waitFor;
using testing::waitForData;

template <typename T>
struct Pair {
  Topic<T> topic;
  Writer<T> writer;
  Reader<T> reader;
};

template <typename T>
Pair<T> makePair(const Participant& pp, const std::string& base, const QosBuilder& qos) {
  Pair<T> p;
  auto topic = Topic<T>::create(pp, testTopicName(base));
  EXPECT_TRUE(topic) << topic.status().toString();
  p.topic = std::move(*topic);
  auto writer = Writer<T>::create(pp, p.topic, qos.get());
  EXPECT_TRUE(writer) << writer.status().toString();
  p.writer = std::move(*writer);
  auto reader = Reader<T>::create(pp, p.topic, qos.get());
  EXPECT_TRUE(reader) << reader.status().toString();
  p.reader = std::move(*reader);
  return p;
}

TEST(RoundTrip, FullSizeObservationArrivesIntactAndDecodesToThePipelineType) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto p = makePair<divnav_msg_Observation>(domain->participant, "obs", streamQos());
  Sample<divnav_msg_Observation> out_msg;
  testing::ObservationBuffers buffers;
  testing::fillObservation(out_msg, buffers, 640, 480, 3);
  ASSERT_TRUE(p.writer.write(out_msg.get()));
  ASSERT_TRUE(waitForData(domain->participant, p.reader, 5000));
  Sample<divnav_msg_Observation> in;
  dds_sample_info_t info{};
  auto got = p.reader.takeNext(in, info);
  ASSERT_TRUE(got && *got);
  EXPECT_TRUE(testing::observationMatches(in.get(), 640, 480, 3));
  // The product's decoder (the bridge's codec) turns it into the pipeline's message.
  bridge::ObservationCodec codec;
  dataflow::ObservationMsg obs;
  auto decoded = codec.decode(in.get(), obs);
  ASSERT_TRUE(decoded && *decoded) << decoded.status().toString();
  EXPECT_EQ(obs.width_px, 640);
  EXPECT_EQ(obs.height_px, 480);
  EXPECT_DOUBLE_EQ(obs.T_W_C(0, 3), 3.0);
  EXPECT_EQ(std::memcmp(obs.depth_m.data(), in->depth_m._buffer, obs.depth_m.size() * 4), 0);
  // Nothing more in the cache.
  got = p.reader.takeNext(in, info);
  ASSERT_TRUE(got);
  EXPECT_FALSE(*got);
}

TEST(RoundTrip, TakeReusesTheBuffersOfTheCallerSample) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto p = makePair<divnav_msg_Observation>(domain->participant, "obs", streamQos());
  Sample<divnav_msg_Observation> in;
  const float* first_buffer = nullptr;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    Sample<divnav_msg_Observation> msg;
    testing::ObservationBuffers buffers;
    testing::fillObservation(msg, buffers, 320, 240, seed);
    ASSERT_TRUE(p.writer.write(msg.get()));
    ASSERT_TRUE(waitForData(domain->participant, p.reader, 5000));
    dds_sample_info_t info{};
    auto got = p.reader.takeNext(in, info);
    ASSERT_TRUE(got && *got);
    EXPECT_TRUE(testing::observationMatches(in.get(), 320, 240, seed));
    if (seed == 1) first_buffer = in->depth_m._buffer;
    EXPECT_EQ(in->depth_m._buffer, first_buffer) << "same-size take should reuse the buffer";
  }
}

TEST(RoundTrip, PatchEmbeddingsAtEncoderSize) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto p = makePair<divnav_msg_PatchEmbeddings>(domain->participant, "patches", streamQos());
  constexpr std::uint32_t kRows = 24, kCols = 24, kDim = 768;
  std::vector<float> data(kRows * kCols * kDim);
  for (std::size_t i = 0; i < data.size(); ++i) {
    // Unit-norm-ish rows are not required by the transport; validate() needs non-zero, finite.
    data[i] = static_cast<float>((i % 97) + 1) / 97.0f;
  }
  Sample<divnav_msg_PatchEmbeddings> msg;
  msg->header.source_stamp_ns = 123;
  msg->header.source_seq = 7;
  msg->header.seq = 1;
  msg->grid_rows = kRows;
  msg->grid_cols = kCols;
  msg->dim = kDim;
  lend(msg->data, data.data(), data.size());
  ASSERT_TRUE(p.writer.write(msg.get()));
  ASSERT_TRUE(waitForData(domain->participant, p.reader, 5000));
  Sample<divnav_msg_PatchEmbeddings> in;
  dds_sample_info_t info{};
  auto got = p.reader.takeNext(in, info);
  ASSERT_TRUE(got && *got);
  EXPECT_EQ(in->header.source_seq, 7u);
  EXPECT_EQ(in->header.source_stamp_ns, 123);
  ASSERT_EQ(in->data._length, data.size());
  EXPECT_EQ(std::memcmp(in->data._buffer, data.data(), data.size() * sizeof(float)), 0);
  bridge::PatchEmbeddingsCodec codec;
  dataflow::PatchEmbeddingsMsg patches;
  auto decoded = codec.decode(in.get(), patches);
  ASSERT_TRUE(decoded && *decoded) << decoded.status().toString();
  EXPECT_EQ(patches.view().patchCount(), kRows * kCols);
}

TEST(RoundTrip, MapTileWithHalfFeaturesAndLoanedTake) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto p = makePair<divnav_msg_MapTile>(domain->participant, "tiles", durableStateQos());
  constexpr std::uint32_t kDim = 768;
  std::vector<float> precision(256), checked(256), obstacle(256);
  std::vector<std::uint16_t> f16(256 * kDim);
  for (std::size_t i = 0; i < 256; ++i) {
    precision[i] = static_cast<float>(i);
    checked[i] = static_cast<float>(i) * 0.5f;
    obstacle[i] = (i % 3 == 0) ? 1.0f : 0.0f;
  }
  for (std::size_t i = 0; i < f16.size(); ++i) {
    f16[i] = floatToHalf(static_cast<float>(static_cast<int>(i % 2001) - 1000) / 1024.0f);
  }
  Sample<divnav_msg_MapTile> msg;
  msg->tile_index = 5;
  msg->tile_row = 0;
  msg->tile_col = 5;
  msg->grid = divnav_msg_GridInfo{600, 600, 0.1f, -30.0f, -30.0f};
  msg->version = 9;
  msg->feature_dim = kDim;
  lend(msg->precision, precision.data(), precision.size());
  lend(msg->checked_precision, checked.data(), checked.size());
  lend(msg->obstacle, obstacle.data(), obstacle.size());
  msg->feature_encoding = divnav_msg_FEATURE_F16;
  lend(msg->features_f16, f16.data(), f16.size());
  ASSERT_TRUE(p.writer.write(msg.get()));
  ASSERT_TRUE(waitForData(domain->participant, p.reader, 5000));
  auto loan = p.reader.takeLoaned(4);
  ASSERT_TRUE(loan) << loan.status().toString();
  ASSERT_EQ(loan->size(), 1u);
  ASSERT_TRUE(loan->validData(0));
  const divnav_msg_MapTile& in = (*loan)[0];
  EXPECT_EQ(in.tile_index, 5u);
  EXPECT_EQ(in.version, 9u);
  EXPECT_EQ(in.grid.rows, 600u);
  EXPECT_EQ(in.feature_encoding, divnav_msg_FEATURE_F16);
  ASSERT_EQ(in.features_f16._length, f16.size());
  EXPECT_EQ(std::memcmp(in.features_f16._buffer, f16.data(), f16.size() * 2), 0);
  EXPECT_EQ(in.features_f32._length, 0u);
  for (std::size_t i = 0; i < 256; ++i) ASSERT_EQ(in.checked_precision._buffer[i], checked[i]);
  // Values survive the f16 trip exactly (multiples of 1/1024 in [-1000/1024, 1000/1024]).
  EXPECT_EQ(halfToFloat(in.features_f16._buffer[1]), -999.0f / 1024.0f);
}

TEST(RoundTrip, QuerySetStringsEnumsAndEmbeddings) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto p = makePair<divnav_msg_QuerySet>(domain->participant, "queries", streamQos());
  Sample<divnav_msg_QuerySet> msg;
  msg->query_id = 42;
  std::snprintf(msg->instruction, sizeof(msg->instruction), "find the towel near the sink");
  std::vector<divnav_msg_Text> texts(2);
  std::snprintf(texts[0], sizeof(divnav_msg_Text), "towel");
  std::snprintf(texts[1], sizeof(divnav_msg_Text), "sink");
  std::vector<divnav_msg_TargetKind> kinds = {divnav_msg_TARGET_EXPLICIT,
                                              divnav_msg_TARGET_EXPLICIT};
  std::vector<divnav_msg_Name> relations(2);
  std::snprintf(relations[0], sizeof(divnav_msg_Name), "%s", "");
  std::snprintf(relations[1], sizeof(divnav_msg_Name), "near");
  std::vector<float> embeddings(2 * 768, 1.0f / std::sqrt(768.0f));
  lend(msg->texts, texts.data(), texts.size());
  lend(msg->kinds, kinds.data(), kinds.size());
  lend(msg->relations, relations.data(), relations.size());
  msg->embedding_dim = 768;
  lend(msg->embeddings, embeddings.data(), embeddings.size());
  ASSERT_TRUE(p.writer.write(msg.get()));
  ASSERT_TRUE(waitForData(domain->participant, p.reader, 5000));
  Sample<divnav_msg_QuerySet> in;
  dds_sample_info_t info{};
  auto got = p.reader.takeNext(in, info);
  ASSERT_TRUE(got && *got);
  EXPECT_EQ(in->query_id, 42u);
  EXPECT_STREQ(in->instruction, "find the towel near the sink");
  ASSERT_EQ(in->texts._length, 2u);
  EXPECT_STREQ(in->texts._buffer[1], "sink");
  EXPECT_STREQ(in->relations._buffer[1], "near");
  EXPECT_EQ(in->kinds._buffer[0], divnav_msg_TARGET_EXPLICIT);
  ASSERT_EQ(in->embeddings._length, 2u * 768u);
  EXPECT_EQ(in->embeddings._buffer[767], embeddings[767]);
}

TEST(RoundTrip, LatestValueTakeKeepsNewestAndCountsDropped) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  // KEEP_LAST 4 on the reader so several samples queue up; takeLatest keeps only the newest.
  QosBuilder qos;
  qos.reliable().keepLast(4);
  auto p = makePair<divnav_msg_StageHealth>(domain->participant, "health", qos);
  for (std::uint64_t t = 1; t <= 3; ++t) {
    Sample<divnav_msg_StageHealth> msg;
    std::snprintf(msg->stage, sizeof(msg->stage), "update");
    msg->ticks = t;
    ASSERT_TRUE(p.writer.write(msg.get()));
  }
  ASSERT_TRUE(waitFor(
      [&] {
        auto loan = p.reader.readLoaned(4);
        return loan && loan->size() == 3;
      },
      5000));
  Sample<divnav_msg_StageHealth> in;
  dds_sample_info_t info{};
  std::uint64_t dropped = 0;
  auto taken = p.reader.takeLatest(in, info, dropped);
  ASSERT_TRUE(taken) << taken.status().toString();
  EXPECT_EQ(*taken, 3u);
  EXPECT_EQ(dropped, 2u);
  EXPECT_EQ(in->ticks, 3u);
  EXPECT_STREQ(in->stage, "update");
}

TEST(RoundTrip, GuardConditionWakesAWaitSetForShutdown) {
  auto domain = joinTestDomain();
  ASSERT_TRUE(domain) << domain.status().toString();
  auto ws = WaitSet::create(domain->participant);
  auto guard = GuardCondition::create(domain->participant);
  ASSERT_TRUE(ws && guard);
  ASSERT_TRUE(ws->attach(*guard, 77));
  dds_attach_t token[2] = {0, 0};
  auto n = ws->wait(token, 1'000'000);  // 1 ms, nothing triggered
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 0u);
  std::thread trigger([&] { (void)guard->set(true); });
  n = ws->wait(token, 5'000'000'000LL);
  trigger.join();
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 1u);
  EXPECT_EQ(token[0], 77);
  auto was = guard->take();
  ASSERT_TRUE(was);
  EXPECT_TRUE(*was);
}

}  // namespace
}  // namespace divnav::dds
