// Codecs without DDS: every message type survives encode -> decode unchanged; bad samples are
// refused with an error naming the problem; CellMeasurements are chunked and reassembled.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "divnav/bridge/codecs.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/runtime/host_clock.hpp"

namespace divnav::bridge {
namespace {

using namespace dataflow;

/// Encodes msg, deep-copies nothing: decodes each written sample directly (the lent buffers are
/// still alive), returns the decoded message once complete.
template <typename Codec>
typename Codec::Msg roundTrip(const typename Codec::Msg& msg, int* samples = nullptr,
                              Codec codec = Codec()) {
  typename Codec::Msg out;
  Codec rx = codec;
  int n = 0;
  bool complete = false;
  Status s = codec.encode(msg, [&](const typename Codec::Idl& sample) {
    ++n;
    auto r = rx.decode(sample, out);
    EXPECT_TRUE(r.hasValue()) << r.status().toString();
    complete = r.hasValue() && *r;
    return Status::ok();
  });
  EXPECT_TRUE(s.isOk()) << s.toString();
  EXPECT_TRUE(complete);
  if (samples != nullptr) *samples = n;
  return out;
}

/// Encodes msg, lets `change` edit a copy of the (first) sample as a remote writer could, and
/// returns what a fresh receiver's decode() makes of it (ok: decoded and complete).
template <typename Codec, typename Change>
Status decodeChanged(const typename Codec::Msg& msg, Change change) {
  Codec tx;
  Status result(ErrorCode::kInternal, "no sample written");
  bool first = true;
  const Status s = tx.encode(msg, [&](const typename Codec::Idl& sample) {
    if (!first) return Status::ok();
    first = false;
    typename Codec::Idl copy = sample;  // shallow: the lent buffers are still alive
    change(copy);
    Codec rx;
    typename Codec::Msg out;
    auto r = rx.decode(copy, out);
    result = !r.hasValue() ? r.status()
             : *r          ? Status::ok()
                           : Status(ErrorCode::kInternal, "incomplete");
    return Status::ok();
  });
  EXPECT_TRUE(s.isOk()) << s.toString();
  return result;
}

ObservationMsg observation() {
  ObservationMsg o;
  o.header = MsgHeader{123, 7, 9, 456};
  o.width_px = 8;
  o.height_px = 6;
  o.depth_m.assign(48, 1.5f);
  o.depth_m[3] = std::nanf("");  // no reading: allowed
  o.rgb.assign(48 * 3, 9);
  o.labels.assign(48, 4);
  o.intrinsics = CameraIntrinsics::fromHorizontalFov(8, 6, 90.0);
  o.T_W_C(0, 3) = 1.25;
  return o;
}

TEST(Codecs, ObservationRoundTripsAndBadOnesAreRefused) {
  const ObservationMsg o = observation();
  const ObservationMsg r = roundTrip<ObservationCodec>(o);
  EXPECT_EQ(r.header.source_seq, 7u);
  EXPECT_EQ(r.header.source_stamp_ns, 123);
  EXPECT_EQ(r.rgb, o.rgb);
  EXPECT_EQ(r.labels, o.labels);
  EXPECT_TRUE(std::isnan(r.depth_m[3]));
  EXPECT_EQ(r.depth_m[4], 1.5f);
  EXPECT_EQ(r.T_W_C, o.T_W_C);
  EXPECT_EQ(r.intrinsics.fx_px, o.intrinsics.fx_px);

  ObservationCodec codec;
  int refused = 0;
  auto expectRefused = [&](const ObservationMsg& bad) {
    ObservationMsg out;
    (void)codec.encode(bad, [&](const divnav_msg_Observation& s) {
      ObservationCodec rx;
      auto dec = rx.decode(s, out);
      EXPECT_FALSE(dec.hasValue());
      refused += !dec.hasValue();
      return Status::ok();
    });
  };
  ObservationMsg bad = o;
  bad.depth_m.pop_back();
  expectRefused(bad);
  bad = o;
  bad.T_W_C(1, 3) = std::nan("");
  expectRefused(bad);
  bad = o;
  bad.T_W_C(0, 0) = 2.0;  // not rigid
  expectRefused(bad);
  bad = o;
  bad.rgb.resize(10);
  expectRefused(bad);
  EXPECT_EQ(refused, 4);
}

// The first process that sends a frame's data over DDS marks its stamp with its host and the
// shared clock; later hops keep that mark, and a process off the network marks nothing.
TEST(Codecs, TheHeaderIsMarkedWithTheSendingHostOnce) {
  dataflow::MsgHeader h;
  h.source_stamp_ns = dataflow::monotonicNowNs() - 1'000'000'000;
  h.source_seq = 4;
  divnav_msg_Header wire{};
  runtime::setLocalHost("");
  toHeader(h, wire);
  EXPECT_EQ(wire.source_host, 0u);
  EXPECT_EQ(wire.source_wall_ns, 0);
  runtime::setLocalHost("robot");
  toHeader(h, wire);
  EXPECT_EQ(wire.source_host, runtime::hostIdOf("robot"));
  EXPECT_NEAR(static_cast<double>(runtime::wallNowNs() - wire.source_wall_ns), 1e9, 5e8);
  dataflow::MsgHeader back;
  fromHeader(wire, back);
  EXPECT_EQ(back.source_host, wire.source_host);
  EXPECT_EQ(back.source_wall_ns, wire.source_wall_ns);
  EXPECT_EQ(back.source_stamp_ns, h.source_stamp_ns);
  // Forwarded by a process on another host: the robot's mark stays.
  runtime::setLocalHost("offboard");
  toHeader(back, wire);
  EXPECT_EQ(wire.source_host, runtime::hostIdOf("robot"));
  EXPECT_EQ(wire.source_wall_ns, back.source_wall_ns);
  runtime::setLocalHost("");
}

TEST(Codecs, CellMeasurementsAreChunkedAndReassembled) {
  CellMeasurementsMsg m;
  m.header.source_seq = 3;
  m.header.seq = 11;
  m.grid_size_x = 100;
  m.grid_size_y = 80;
  m.cell_size_m = 0.1;
  m.cells.feature_dim = 4;
  const int n = 2500;
  for (int i = 0; i < n; ++i) {
    m.cells.cell_index.push_back(i * 3);
    m.cells.precision.push_back(0.5f + i);
    m.cells.obstacle.push_back(static_cast<float>(i % 2));
    m.cells.obstacle_weight.push_back(1.0f);
    for (int k = 0; k < 4; ++k) m.cells.features.push_back(0.01f * (i + k));
  }
  m.cells.camera_x_m = 1.5;
  m.cells.camera_y_m = -2.0;
  int samples = 0;
  const CellMeasurementsMsg r = roundTrip<CellMeasurementsCodec>(m, &samples);
  EXPECT_EQ(samples, 3);  // 1024 + 1024 + 452
  EXPECT_EQ(r.cells.cell_index, m.cells.cell_index);
  EXPECT_EQ(r.cells.features, m.cells.features);
  EXPECT_EQ(r.cells.precision, m.cells.precision);
  EXPECT_EQ(r.cells.obstacle_weight, m.cells.obstacle_weight);
  EXPECT_EQ(r.cell_size_m, 0.1);
  EXPECT_EQ(r.cells.camera_y_m, -2.0);

  // A lost chunk drops the frame; an index outside the grid is refused.
  CellMeasurementsCodec tx, rx;
  CellMeasurementsMsg out;
  int k = 0, errors = 0, complete = 0;
  (void)tx.encode(m, [&](const divnav_msg_CellMeasurements& s) {
    if (k++ == 1) return Status::ok();  // chunk 1 lost
    auto d = rx.decode(s, out);
    errors += !d.hasValue();
    complete += d.hasValue() && *d;
    return Status::ok();
  });
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(complete, 0);
  m.cells.cell_index[5] = 100 * 80;
  (void)tx.encode(m, [&](const divnav_msg_CellMeasurements& s) {
    auto d = rx.decode(s, out);
    if (s.chunk_index == 0) {
      EXPECT_FALSE(d.hasValue());
    }
    return Status::ok();
  });
}

TEST(Codecs, MapTileLayersQueryWindowsRoundTrip) {
  MapTileMsg t;
  t.tile_index = 5;
  t.grid_size_x = t.grid_size_y = 64;
  t.cell_size_m = 0.1;
  t.feature_dim = 2;
  t.map_epoch = 1;
  t.tile.tile_x = 1;
  t.tile.tile_y = 1;
  t.tile.precision.assign(256, 2.0f);
  t.tile.checked_precision.assign(256, 1.0f);
  t.tile.obstacle.assign(256, 0.0f);
  t.tile.features_f32.assign(512, 0.25f);
  t.tile.version = 42;
  const MapTileMsg rt = roundTrip<MapTileCodec>(t);
  EXPECT_EQ(rt.tile.features_f32, t.tile.features_f32);
  EXPECT_EQ(rt.tile.version, 42u);
  EXPECT_EQ(rt.tile.tile_x, 1);

  LayersMsg l;
  l.layers.size_x = 4;
  l.layers.size_y = 3;
  for (auto* v : {&l.layers.observed, &l.layers.explored, &l.layers.checked, &l.layers.occupied,
                  &l.layers.navigable}) {
    v->assign(12, 1);
  }
  l.layers.checked[2] = 0;
  l.query_id = 3;
  l.cell_size_m = 0.1;
  const LayersMsg rl = roundTrip<LayersCodec>(l);
  EXPECT_EQ(rl.layers.checked, l.layers.checked);
  EXPECT_EQ(rl.query_id, 3u);

  QuerySetMsg q;
  q.query_id = 2;
  q.instruction = "the cup on the table";
  q.texts = {"cup", "table"};
  q.embedding_dim = 2;
  q.embeddings = {1.0f, 0.0f, 0.0f, 1.0f};
  q.decomposition.primary = "cup";
  q.decomposition.targets.push_back({"cup", TargetKind::kExplicit, true, "", true, {"red"}});
  q.decomposition.targets.push_back({"table", TargetKind::kExplicit, false, "on", true, {}});
  q.decomposition.query_set = q.texts;
  const QuerySetMsg rq = roundTrip<QuerySetCodec>(q);
  EXPECT_EQ(rq.texts, q.texts);
  EXPECT_EQ(rq.embeddings, q.embeddings);
  ASSERT_EQ(rq.decomposition.targets.size(), 2u);
  EXPECT_EQ(rq.decomposition.targets[0].attributes, std::vector<std::string>{"red"});
  EXPECT_EQ(rq.decomposition.targets[1].relation, "on");

  MapWindowMsg w;
  w.query_id = 2;
  w.grid_size_x = 10;
  w.grid_size_y = 8;
  w.window = CellWindow{2, 3, 4, 2};
  w.layers = 2;
  w.alpha = 0.9f;
  w.values.assign(16, 0.5f);
  const MapWindowMsg rs = roundTrip<SimilarityCodec>(w);
  EXPECT_EQ(rs.values, w.values);
  EXPECT_EQ(rs.window.x_begin, 2);
  EXPECT_EQ(rs.window.size_y, 2);
  w.layers = 1;
  w.values.assign(8, 0.25f);
  w.full = true;
  const MapWindowMsg rc = roundTrip<CombinedCodec>(w);
  EXPECT_TRUE(rc.full);
  EXPECT_EQ(rc.values, w.values);
  // NaN in a window is refused.
  w.values[3] = std::nanf("");
  CombinedCodec cc;
  MapWindowMsg out;
  (void)cc.encode(w, [&](const divnav_msg_CombinedMap& s) {
    CombinedCodec rx;
    EXPECT_FALSE(rx.decode(s, out).hasValue());
    return Status::ok();
  });
}

/// Layers go as bits (8 cells a byte); a one-byte-a-cell sample (an older recording) is still
/// read; set bits past the last cell and values other than 0/1 are refused.
TEST(Codecs, ExplorationLayersTravelAsBitsAndBadPackingsAreRefused) {
  LayersMsg l;
  l.layers.size_x = 5;
  l.layers.size_y = 3;  // 15 cells: 2 bytes a layer, one padding bit
  for (auto* v : {&l.layers.observed, &l.layers.explored, &l.layers.checked, &l.layers.occupied,
                  &l.layers.navigable}) {
    v->assign(15, 0);
  }
  l.layers.observed = {1, 0, 1, 1, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1};
  l.layers.navigable[14] = 1;
  l.cell_size_m = 0.1;
  LayersCodec tx;
  int samples = 0;
  ASSERT_TRUE(tx.encode(l, [&](const divnav_msg_ExplorationLayers& s) {
                  ++samples;
                  EXPECT_EQ(s.packing, divnav_msg_PACK_BITS);
                  EXPECT_EQ(s.observed._length, 2u);
                  EXPECT_EQ(s.observed._buffer[0], 0b00001101);
                  EXPECT_EQ(s.observed._buffer[1], 0b01111111);
                  EXPECT_EQ(s.navigable._buffer[1], 0b01000000);
                  return Status::ok();
                }).isOk());
  EXPECT_EQ(samples, 1);
  const LayersMsg rl = roundTrip<LayersCodec>(l);
  EXPECT_EQ(rl.layers.observed, l.layers.observed);
  EXPECT_EQ(rl.layers.navigable, l.layers.navigable);

  // One byte a cell, as before.
  std::vector<std::uint8_t> bytes[5];
  const Status as_bytes = decodeChanged<LayersCodec>(l, [&](divnav_msg_ExplorationLayers& s) {
    s.packing = divnav_msg_PACK_BYTES;
    const std::vector<std::uint8_t>* src[] = {&l.layers.observed, &l.layers.explored,
                                              &l.layers.checked, &l.layers.navigable,
                                              &l.layers.occupied};
    dds_sequence_octet* dst[] = {&s.observed, &s.explored, &s.searched, &s.navigable, &s.occupied};
    for (int k = 0; k < 5; ++k) {
      bytes[k] = *src[k];
      dds::lend(*dst[k], bytes[k]);
    }
  });
  EXPECT_TRUE(as_bytes.isOk()) << as_bytes.toString();

  std::uint8_t padded[2] = {0b00001101, 0b11111111};  // bit 15 is past the 15 cells
  const Status past = decodeChanged<LayersCodec>(
      l, [&](divnav_msg_ExplorationLayers& s) { dds::lend(s.observed, padded, 2); });
  EXPECT_FALSE(past.isOk());
  EXPECT_NE(past.message().find("past the last cell"), std::string::npos) << past.toString();
  std::uint8_t shorter[1] = {0};
  EXPECT_FALSE(decodeChanged<LayersCodec>(l, [&](divnav_msg_ExplorationLayers& s) {
                 dds::lend(s.explored, shorter, 1);
               }).isOk());
  EXPECT_FALSE(decodeChanged<LayersCodec>(l, [](divnav_msg_ExplorationLayers& s) {
                 s.packing = static_cast<divnav_msg_LayerPacking>(7);
               }).isOk());
  LayersMsg two = l;
  two.layers.checked[3] = 2;
  EXPECT_FALSE(
      tx.encode(two, [](const divnav_msg_ExplorationLayers&) { return Status::ok(); }).isOk());
}

/// The grid-sized messages of a 1200 x 1200 map (the largest of the benchmark's sweep) fit the
/// wire bounds (2048 x 2048 cells); a grid over the bound is refused, not truncated.
TEST(Codecs, AMapOf1200CellsASideFitsTheWireAndALargerThanTheBoundIsRefused) {
  LayersMsg l;
  l.layers.size_x = 1200;
  l.layers.size_y = 1200;
  for (auto* v : {&l.layers.observed, &l.layers.explored, &l.layers.checked, &l.layers.occupied,
                  &l.layers.navigable}) {
    v->assign(1200 * 1200, 0);
  }
  l.layers.explored[1200 * 1200 - 1] = 1;
  l.cell_size_m = 0.1;
  const LayersMsg rl = roundTrip<LayersCodec>(l);
  EXPECT_EQ(rl.layers.size_x, 1200);
  EXPECT_EQ(rl.layers.explored, l.layers.explored);

  MapWindowMsg w;
  w.grid_size_x = w.grid_size_y = 1200;
  w.window = CellWindow{0, 0, 1200, 1200};
  w.layers = 1;
  w.alpha = 0.9f;
  w.full = true;
  w.values.assign(1200 * 1200, 0.5f);
  w.values.back() = 0.75f;
  const MapWindowMsg rc = roundTrip<CombinedCodec>(w);
  EXPECT_EQ(rc.values, w.values);

  MapWindowMsg big = w;
  big.grid_size_x = big.grid_size_y = 2049;
  big.window = CellWindow{0, 0, 16, 16};
  big.full = false;
  big.values.assign(256, 0.5f);
  const Status s = decodeChanged<CombinedCodec>(big, [](divnav_msg_CombinedMap&) {});
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("exceed the bound"), std::string::npos) << s.toString();
}

TEST(Codecs, SmallMessagesRoundTrip) {
  CandidatesMsg c;
  c.items.push_back(
      nav::NavCandidate{nav::CandidateSource::kCluster, CellIndex{3, 4}, 1.0, 2.0, 0.7f, 12});
  c.chosen_index = 0;
  const CandidatesMsg rc = roundTrip<CandidatesCodec>(c);
  ASSERT_EQ(rc.items.size(), 1u);
  EXPECT_EQ(rc.items[0].source, nav::CandidateSource::kCluster);
  EXPECT_EQ(rc.items[0].cell.iy, 4);

  PathMsg path;
  path.query_id = 3;
  path.has_goal = true;
  path.goal_is_object = true;
  path.goal = {4.5, -1.25};
  path.waypoints = {{0.0, 0.0}, {0.1, 0.1}, {0.2, 0.1}};
  path.cost = 0.4;
  path.length_m = 0.34;
  path.plan_error = nav::PlanError::kGoalOccupied;
  const PathMsg rp = roundTrip<PathCodec>(path);
  EXPECT_TRUE(rp.has_goal);
  EXPECT_TRUE(rp.goal_is_object);
  EXPECT_EQ(rp.goal.y_m, -1.25);
  ASSERT_EQ(rp.waypoints.size(), 3u);
  EXPECT_EQ(rp.waypoints[2].x_m, 0.2);
  EXPECT_EQ(rp.cost, 0.4);
  EXPECT_EQ(rp.plan_error, nav::PlanError::kGoalOccupied);
  path.waypoints[1].x_m = std::nan("");  // a NaN waypoint is refused
  PathCodec pc;
  PathMsg pout;
  (void)pc.encode(path, [&](const divnav_msg_Path& sample) {
    PathCodec rx;
    EXPECT_FALSE(rx.decode(sample, pout).hasValue());
    return Status::ok();
  });

  ActionMsg a;
  a.kind = ActionKind::kTurnLeft;
  a.action_id = 5;
  EXPECT_EQ(roundTrip<ActionCodec>(a).kind, ActionKind::kTurnLeft);

  InstructionMsg i;
  i.text = "find a chair";
  i.scope = QueryScope::kPrimary;
  const InstructionMsg ri = roundTrip<InstructionCodec>(i);
  EXPECT_EQ(ri.text, "find a chair");
  EXPECT_EQ(ri.scope, QueryScope::kPrimary);
  i.scope = QueryScope::kStated;
  EXPECT_EQ(roundTrip<InstructionCodec>(i).scope, QueryScope::kStated);

  DetectionsMsg d;
  DetectionItem item;
  item.detection.label = "chair";
  item.detection.score = 0.8f;
  item.detection.box = PixelBox{1, 2, 3, 4};
  item.has_position = true;
  item.position_W[2] = 0.5;
  d.items.push_back(item);
  const DetectionsMsg rd = roundTrip<DetectionsCodec>(d);
  EXPECT_EQ(rd.items[0].detection.label, "chair");
  EXPECT_EQ(rd.items[0].position_W[2], 0.5);

  ValidationResultMsg v;
  v.ok = true;
  v.reason = "fine";
  v.latency_ns = 77;
  EXPECT_EQ(roundTrip<ValidationResultCodec>(v).latency_ns, 77);

  MissionStatusMsg ms;
  ms.state = nav::MissionState::kTerminatedNotFound;
  ms.target_count = 3;
  ms.checked_resets = 2;
  ms.termination = nav::TerminationReason::kNoCandidates;
  ms.header.search_epoch = 4;
  ms.validations = 9;
  ms.rejections = 5;
  ms.approach_timeouts = 2;
  const MissionStatusMsg rms = roundTrip<MissionStatusCodec>(ms);
  EXPECT_EQ(rms.state, nav::MissionState::kTerminatedNotFound);
  EXPECT_EQ(rms.checked_resets, 2u);
  EXPECT_EQ(rms.termination, nav::TerminationReason::kNoCandidates);
  EXPECT_EQ(rms.header.search_epoch, 4u);
  EXPECT_EQ(rms.validations, 9u);
  EXPECT_EQ(rms.rejections, 5u);
  EXPECT_EQ(rms.approach_timeouts, 2u);

  GroundTruthMsg g;
  g.targets.push_back(GroundTruthTarget{"the cup", "simple", 9, {1, 2, 3}});
  EXPECT_EQ(roundTrip<GroundTruthCodec>(g).targets[0].instance_id, 9u);

  // A string over its IDL bound is refused on the sending side.
  InstructionCodec ic;
  InstructionMsg longer;
  longer.text.assign(2000, 'x');
  EXPECT_FALSE(ic.encode(longer, [](const divnav_msg_Instruction&) { return Status::ok(); }));
  // A query scope outside the enum is refused on the receiving side.
  divnav_msg_Instruction bad_scope{};
  bad_scope.scope = static_cast<divnav_msg_QueryScope>(7);
  InstructionMsg rx;
  EXPECT_FALSE(ic.decode(bad_scope, rx).hasValue());
}

TEST(Codecs, EnumsFromTheWireOutsideTheirRangeAreRefusedAndChangeNothing) {
  // Every state and reason survives the trip as itself (the IDL lists them in the C++ order).
  for (int v = 0; v <= static_cast<int>(nav::MissionState::kWaiting); ++v) {
    MissionStatusMsg ms;
    ms.state = static_cast<nav::MissionState>(v);
    ms.termination = static_cast<nav::TerminationReason>(
        v % (static_cast<int>(nav::TerminationReason::kNotUnderstood) + 1));
    const MissionStatusMsg r = roundTrip<MissionStatusCodec>(ms);
    EXPECT_EQ(r.state, ms.state) << nav::missionStateName(ms.state);
    EXPECT_EQ(r.termination, ms.termination);
  }
  for (int v = 0; v <= static_cast<int>(nav::PlanError::kTimeout); ++v) {
    PathMsg p;
    p.plan_error = static_cast<nav::PlanError>(v);
    EXPECT_EQ(roundTrip<PathCodec>(p).plan_error, p.plan_error);
  }
  MissionStatusMsg before;
  before.state = nav::MissionState::kSearching;
  before.step = 12;
  MissionStatusMsg out = before;
  MissionStatusCodec mc;
  divnav_msg_MissionStatus bad_state{};
  std::uint32_t raw = divnav_msg_MISSION_WAITING + 1;
  std::memcpy(&bad_state.state, &raw, sizeof raw);
  EXPECT_EQ(mc.decode(bad_state, out).status().code(), ErrorCode::kOutOfRange);
  divnav_msg_MissionStatus next_reason{};
  raw = divnav_msg_TERMINATION_NOT_UNDERSTOOD + 1;
  std::memcpy(&next_reason.termination, &raw, sizeof raw);
  EXPECT_EQ(mc.decode(next_reason, out).status().code(), ErrorCode::kOutOfRange);
  divnav_msg_MissionStatus bad_reason{};
  raw = 0xFFFFFFFFu;
  std::memcpy(&bad_reason.termination, &raw, sizeof raw);
  EXPECT_EQ(mc.decode(bad_reason, out).status().code(), ErrorCode::kOutOfRange);
  EXPECT_EQ(out.state, before.state);
  EXPECT_EQ(out.step, before.step);
  PathCodec pc;
  divnav_msg_Path bad_plan{};
  raw = divnav_msg_PLAN_TIMEOUT + 1;
  std::memcpy(&bad_plan.plan_error, &raw, sizeof raw);
  PathMsg pout;
  pout.plan_error = nav::PlanError::kNoPath;
  EXPECT_EQ(pc.decode(bad_plan, pout).status().code(), ErrorCode::kOutOfRange);
  EXPECT_EQ(pout.plan_error, nav::PlanError::kNoPath);
}

}  // namespace
}  // namespace divnav::bridge

namespace divnav::bridge {
namespace {

TEST(Codecs, PoseRoundTripsAndANonRigidOneIsRefused) {
  dataflow::PoseMsg p;
  p.header.source_seq = 12;
  p.T_W_C.block<3, 1>(0, 3) = Eigen::Vector3d(1.5, -2.0, 0.88);
  const dataflow::PoseMsg r = roundTrip<PoseCodec>(p);
  EXPECT_EQ(r.header.source_seq, 12u);
  EXPECT_EQ(r.T_W_C, p.T_W_C);
  PoseCodec codec;
  divnav_msg_Pose bad{};
  for (int i = 0; i < 16; ++i) bad.T_W_C[i] = i % 5 == 0 ? 1.0 : 0.0;
  bad.T_W_C[0] = 2.0;  // a scale, not a rotation
  dataflow::PoseMsg out = p;
  EXPECT_EQ(codec.decode(bad, out).status().code(), ErrorCode::kBadPose);
  EXPECT_EQ(out.T_W_C, p.T_W_C);  // unchanged
  bad.T_W_C[0] = std::nan("");
  EXPECT_EQ(codec.decode(bad, out).status().code(), ErrorCode::kNonFinite);
}

}  // namespace
}  // namespace divnav::bridge

// ---- issue 17: relations, not-understood sets, satisfaction evidence, termination detail ----

namespace divnav::bridge {
namespace {

using namespace dataflow;

/// Unit rows of `dim` values: row r has 1 at (r % dim).
std::vector<float> unitRows(std::size_t rows, int dim) {
  std::vector<float> v(rows * static_cast<std::size_t>(dim), 0.0f);
  for (std::size_t r = 0; r < rows; ++r) v[r * dim + r % dim] = 1.0f;
  return v;
}

/// "the cup not in the kitchen, between the sofa and the tv, within 2.5 m": two relations, the
/// related texts not in Q as relation texts.
QuerySetMsg relationQuerySet() {
  QuerySetMsg q;
  q.query_id = 7;
  q.instruction = "the cup not in the kitchen between the sofa and the tv";
  q.texts = {"cup", "table"};
  q.embedding_dim = 3;
  q.embeddings = unitRows(2, 3);
  q.relation_texts = {"kitchen", "sofa", "tv"};
  q.relation_embeddings = unitRows(3, 3);
  q.apply_relations = true;
  Decomposition& d = q.decomposition;
  d.instruction = q.instruction;
  d.primary = "cup";
  d.source = "rules";
  d.targets.push_back({"cup", TargetKind::kExplicit, true, "", true, {}});
  d.targets.push_back({"table", TargetKind::kInferred, false, "on", true, {}});
  d.query_set = q.texts;
  d.dropped.push_back({"kitchen", "non-proximity relation 'not in'"});
  d.relations.push_back({RelationKind::kNegativeContainment, "not in", {"kitchen"}, {}, true});
  d.relations.push_back({RelationKind::kBetween, "between", {"sofa", "tv"}, 2.5f, true});
  d.relations.push_back({RelationKind::kDirectional, "left of", {"lamp"}, {}, false});
  return q;
}

void expectSameRelations(const std::vector<RelationConstraint>& got,
                         const std::vector<RelationConstraint>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].kind, want[i].kind) << i;
    EXPECT_EQ(got[i].relation, want[i].relation) << i;
    EXPECT_EQ(got[i].related, want[i].related) << i;
    EXPECT_EQ(got[i].radius_m, want[i].radius_m) << i;
    EXPECT_EQ(got[i].mapped, want[i].mapped) << i;
  }
}

TEST(Codecs, QuerySetRelationsAndRelationTextsRoundTrip) {
  const QuerySetMsg q = relationQuerySet();
  ASSERT_TRUE(q.validate().isOk()) << q.validate().toString();
  const QuerySetMsg r = roundTrip<QuerySetCodec>(q);
  EXPECT_EQ(r.texts, q.texts);
  EXPECT_EQ(r.embeddings, q.embeddings);
  EXPECT_EQ(r.relation_texts, q.relation_texts);
  EXPECT_EQ(r.relation_embeddings, q.relation_embeddings);
  EXPECT_TRUE(r.apply_relations);
  EXPECT_TRUE(r.decomposition.understood);
  EXPECT_EQ(r.decomposition.not_understood_reason, "");
  expectSameRelations(r.decomposition.relations, q.decomposition.relations);
  ASSERT_EQ(r.decomposition.relations.size(), 3u);
  EXPECT_FALSE(r.decomposition.relations[0].radius_m.has_value());  // "not in": none stated
  EXPECT_EQ(r.decomposition.relations[1].radius_m, 2.5f);
  EXPECT_EQ(r.decomposition.relations[1].related, (std::vector<std::string>{"sofa", "tv"}));
  EXPECT_FALSE(r.decomposition.relations[2].mapped);

  // Every kind survives as itself (the IDL enum lists them in the C++ order).
  for (const RelationKind k : kAllRelationKinds) {
    QuerySetMsg one = q;
    one.decomposition.relations = {{k, "rel", {"x"}, 1.0f, isMappedRelation(k)}};
    EXPECT_EQ(roundTrip<QuerySetCodec>(one).decomposition.relations.at(0).kind, k)
        << relationKindName(k);
  }

  // The validation request carries the same decomposition.
  ValidationRequestMsg v;
  v.instruction = q.instruction;
  v.decomposition = q.decomposition;
  const ValidationRequestMsg rv = roundTrip<ValidationRequestCodec>(v);
  expectSameRelations(rv.decomposition.relations, q.decomposition.relations);
  EXPECT_TRUE(rv.decomposition.understood);

  // What cannot go on the wire is refused on the sending side.
  QuerySetCodec tx;
  auto sendable = [&](const QuerySetMsg& m) {
    return tx.encode(m, [](const divnav_msg_QuerySet&) { return Status::ok(); }).isOk();
  };
  EXPECT_TRUE(sendable(q));
  QuerySetMsg bad = q;
  bad.decomposition.relations[1].related.push_back("door");  // 3 related texts
  EXPECT_FALSE(sendable(bad));
  bad = q;
  bad.decomposition.relations[0].related.clear();
  EXPECT_FALSE(sendable(bad));
  bad = q;
  bad.decomposition.relations[1].radius_m = 0.0f;
  EXPECT_FALSE(sendable(bad));
  bad = q;
  bad.decomposition.relations[1].radius_m = std::nanf("");
  EXPECT_FALSE(sendable(bad));
}

TEST(Codecs, ANotUnderstoodQuerySetRoundTripsWithoutTexts) {
  QuerySetMsg q;
  q.query_id = 8;
  q.instruction = "phone is dead where can i charge";
  q.embedding_dim = 768;  // the decompose stage sends its encoder's dim
  q.decomposition.instruction = q.instruction;
  q.decomposition.source = "rules";
  q.decomposition.understood = false;
  q.decomposition.not_understood_reason = "no object to search for";
  ASSERT_TRUE(q.validate().isOk()) << q.validate().toString();
  const QuerySetMsg r = roundTrip<QuerySetCodec>(q);
  EXPECT_FALSE(r.decomposition.understood);
  EXPECT_EQ(r.decomposition.not_understood_reason, "no object to search for");
  EXPECT_TRUE(r.texts.empty());
  EXPECT_TRUE(r.embeddings.empty());
  EXPECT_TRUE(r.relation_texts.empty());
  EXPECT_EQ(r.instruction, q.instruction);
  q.embedding_dim = 0;  // nothing was encoded at all
  EXPECT_FALSE(roundTrip<QuerySetCodec>(q).decomposition.understood);

  // The receiver checks what validate() checks: a not-understood set has no texts and a reason,
  // an understood one has texts.
  auto withText = [](divnav_msg_QuerySet& s) {
    static divnav_msg_Text text = "cup";
    static std::vector<float> e(768, 0.0f);
    e[0] = 1.0f;
    dds::lend(s.texts, &text, 1);
    s.embedding_dim = 768;
    dds::lend(s.embeddings, e);
  };
  EXPECT_TRUE(decodeChanged<QuerySetCodec>(q, [](divnav_msg_QuerySet&) {}).isOk());
  EXPECT_EQ(decodeChanged<QuerySetCodec>(q, withText).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(decodeChanged<QuerySetCodec>(
                q, [](divnav_msg_QuerySet& s) { s.decomposition.not_understood_reason[0] = '\0'; })
                .code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(decodeChanged<QuerySetCodec>(
                q, [](divnav_msg_QuerySet& s) { s.decomposition.understood = true; })
                .code(),
            ErrorCode::kInvalidArgument);  // understood, but no texts
  EXPECT_TRUE(decodeChanged<QuerySetCodec>(q, [&](divnav_msg_QuerySet& s) {
                withText(s);
                s.decomposition.understood = true;
              }).isOk());
}

TEST(Codecs, BadRelationsFromTheWireAreRefused) {
  const QuerySetMsg q = relationQuerySet();
  // A copy of the sample's relations the change may edit (the sample lends the codec's own).
  std::vector<divnav_msg_RelationConstraint> rel;
  auto editRelations = [&](auto edit) {
    return decodeChanged<QuerySetCodec>(q, [&](divnav_msg_QuerySet& s) {
      const auto v = dds::view(s.decomposition.relations);
      rel.assign(v.begin(), v.end());
      edit(rel);
      dds::lend(s.decomposition.relations, rel);
    });
  };
  EXPECT_TRUE(editRelations([](auto&) {}).isOk());
  // An unknown kind: the one after RELATION_OTHER, and all bits set.
  for (const std::uint32_t raw : {std::uint32_t{divnav_msg_RELATION_OTHER} + 1, 0xFFFFFFFFu}) {
    EXPECT_EQ(editRelations([&](auto& r) { std::memcpy(&r[0].kind, &raw, sizeof raw); }).code(),
              ErrorCode::kOutOfRange)
        << raw;
  }
  // 3 related texts (and none) on a relation.
  divnav_msg_Text three[3] = {"sofa", "tv", "door"};
  EXPECT_EQ(editRelations([&](auto& r) { dds::lend(r[1].related, three, 3); }).code(),
            ErrorCode::kOutOfRange);
  EXPECT_EQ(editRelations([&](auto& r) { dds::lend(r[1].related, three, 0); }).code(),
            ErrorCode::kOutOfRange);
  EXPECT_TRUE(editRelations([&](auto& r) { dds::lend(r[1].related, three, 2); }).isOk());
  // A stated radius must be finite and > 0; a negative one is "not stated".
  for (const float radius : {0.0f, std::nanf(""), std::numeric_limits<float>::infinity(),
                             -std::numeric_limits<float>::infinity()}) {
    EXPECT_EQ(editRelations([&](auto& r) { r[1].radius_m = radius; }).code(),
              ErrorCode::kOutOfRange)
        << radius;
  }
  QuerySetMsg out;
  QuerySetCodec tx, rx;
  (void)tx.encode(q, [&](const divnav_msg_QuerySet& sample) {
    divnav_msg_QuerySet s = sample;
    const auto v = dds::view(s.decomposition.relations);
    rel.assign(v.begin(), v.end());
    rel[1].radius_m = -5.0f;
    dds::lend(s.decomposition.relations, rel);
    EXPECT_TRUE(rx.decode(s, out).hasValue());
    return Status::ok();
  });
  ASSERT_EQ(out.decomposition.relations.size(), 3u);
  EXPECT_FALSE(out.decomposition.relations[1].radius_m.has_value());
}

TEST(Codecs, RelationEmbeddingsMustMatchRelationTextsTimesDim) {
  const QuerySetMsg q = relationQuerySet();
  EXPECT_TRUE(decodeChanged<QuerySetCodec>(q, [](divnav_msg_QuerySet&) {}).isOk());
  EXPECT_EQ(decodeChanged<QuerySetCodec>(
                q, [](divnav_msg_QuerySet& s) { --s.relation_embeddings._length; })
                .code(),
            ErrorCode::kSizeMismatch);
  EXPECT_EQ(
      decodeChanged<QuerySetCodec>(q, [](divnav_msg_QuerySet& s) { --s.relation_texts._length; })
          .code(),
      ErrorCode::kSizeMismatch);
  // Sent as the in-process message has them (the codec lends them): refused on arrival.
  QuerySetMsg bad = q;
  bad.relation_embeddings.resize(bad.relation_embeddings.size() - 3);
  EXPECT_EQ(decodeChanged<QuerySetCodec>(bad, [](divnav_msg_QuerySet&) {}).code(),
            ErrorCode::kSizeMismatch);
  // Not unit norm.
  bad = q;
  bad.relation_embeddings[0] = 2.0f;
  EXPECT_EQ(decodeChanged<QuerySetCodec>(bad, [](divnav_msg_QuerySet&) {}).code(),
            ErrorCode::kInvalidArgument);
}

MapWindowMsg combinedWindow() {
  MapWindowMsg w;
  w.query_id = 2;
  w.grid_size_x = 10;
  w.grid_size_y = 8;
  w.window = CellWindow{2, 3, 4, 2};
  w.layers = 1;
  w.alpha = 0.9f;
  w.values.assign(8, 0.25f);
  w.evidence.valid = true;
  w.evidence.level = 0.8f;
  w.evidence.peak = 0.6f;
  w.evidence.peak_cell = 17;
  w.evidence.texts = {{0, 0.8f, 17}, {1, 0.85f, -1}, {3, 0.9f, 79}};  // 79: the last cell
  return w;
}

TEST(Codecs, CombinedMapCarriesTheSatisfactionEvidence) {
  const MapWindowMsg w = combinedWindow();
  ASSERT_TRUE(w.validate().isOk()) << w.validate().toString();
  const MapWindowMsg r = roundTrip<CombinedCodec>(w);
  EXPECT_EQ(r.values, w.values);
  EXPECT_TRUE(r.evidence.valid);
  EXPECT_EQ(r.evidence.level, 0.8f);
  EXPECT_EQ(r.evidence.peak, 0.6f);
  EXPECT_EQ(r.evidence.peak_cell, 17);
  ASSERT_EQ(r.evidence.texts.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.evidence.texts[i].layer, w.evidence.texts[i].layer) << i;
    EXPECT_EQ(r.evidence.texts[i].value, w.evidence.texts[i].value) << i;
    EXPECT_EQ(r.evidence.texts[i].cell, w.evidence.texts[i].cell) << i;
  }

  // Without evidence: valid false stays false (and nothing else comes with it).
  MapWindowMsg none = w;
  none.evidence = SatisfactionEvidence{};
  MapWindowMsg into = w;  // a receiver's message that held evidence before
  CombinedCodec tx, rx;
  (void)tx.encode(none, [&](const divnav_msg_CombinedMap& s) {
    EXPECT_FALSE(s.evidence_valid);
    EXPECT_TRUE(rx.decode(s, into).hasValue());
    return Status::ok();
  });
  EXPECT_FALSE(into.evidence.valid);
  EXPECT_TRUE(into.evidence.texts.empty());
  EXPECT_EQ(into.evidence.peak_cell, -1);

  // The similarity maps carry none: decoded, their evidence is not valid.
  MapWindowMsg s = w;
  s.layers = 2;
  s.values.assign(16, 0.5f);
  EXPECT_FALSE(roundTrip<SimilarityCodec>(s, nullptr).evidence.valid);

  // More peaks than the IDL bound are refused on the sending side.
  MapWindowMsg many = w;
  many.evidence.texts.assign(divnav_msg_kMaxEvidencePeaks + 1, TextPeak{0, 0.5f, 0});
  EXPECT_FALSE(tx.encode(many, [](const divnav_msg_CombinedMap&) { return Status::ok(); }));
  many.evidence.texts.resize(divnav_msg_kMaxEvidencePeaks);
  EXPECT_EQ(roundTrip<CombinedCodec>(many).evidence.texts.size(), divnav_msg_kMaxEvidencePeaks);
}

TEST(Codecs, BadEvidenceFromTheWireIsRefused) {
  const MapWindowMsg w = combinedWindow();
  std::vector<divnav_msg_TextPeak> peaks;
  auto editPeaks = [&](auto edit) {
    return decodeChanged<CombinedCodec>(w, [&](divnav_msg_CombinedMap& s) {
      const auto v = dds::view(s.evidence_texts);
      peaks.assign(v.begin(), v.end());
      edit(s, peaks);
      dds::lend(s.evidence_texts, peaks);
    });
  };
  EXPECT_TRUE(editPeaks([](auto&, auto&) {}).isOk());
  // A NaN (or infinite) value.
  EXPECT_EQ(editPeaks([](auto&, auto& p) { p[1].value = std::nanf(""); }).code(),
            ErrorCode::kNonFinite);
  EXPECT_EQ(
      editPeaks([](auto&, auto& p) { p[0].value = std::numeric_limits<float>::infinity(); }).code(),
      ErrorCode::kNonFinite);
  EXPECT_EQ(editPeaks([](auto& s, auto&) { s.evidence_level = std::nanf(""); }).code(),
            ErrorCode::kNonFinite);
  EXPECT_EQ(editPeaks([](auto& s, auto&) { s.evidence_peak = std::nanf(""); }).code(),
            ErrorCode::kNonFinite);
  // A cell outside the 10 x 8 grid (-1 is allowed: an empty map).
  EXPECT_EQ(editPeaks([](auto&, auto& p) { p[2].cell = 80; }).code(), ErrorCode::kOutOfRange);
  EXPECT_EQ(editPeaks([](auto&, auto& p) { p[2].cell = -2; }).code(), ErrorCode::kOutOfRange);
  EXPECT_EQ(editPeaks([](auto& s, auto&) { s.evidence_peak_cell = 80; }).code(),
            ErrorCode::kOutOfRange);
  EXPECT_TRUE(editPeaks([](auto& s, auto&) { s.evidence_peak_cell = -1; }).isOk());
  // A layer past the maps.
  EXPECT_EQ(editPeaks([](auto&, auto& p) { p[0].layer = 64; }).code(), ErrorCode::kOutOfRange);
  // More than 32 peaks.
  EXPECT_EQ(editPeaks([](auto&, auto& p) {
              p.assign(divnav_msg_kMaxEvidencePeaks + 1, divnav_msg_TextPeak{0, 0.5f, 0});
            }).code(),
            ErrorCode::kOutOfRange);
  // Checked when not valid too: the sample's values are a remote writer's.
  EXPECT_EQ(editPeaks([](auto& s, auto& p) {
              s.evidence_valid = false;
              p[0].value = std::nanf("");
            }).code(),
            ErrorCode::kNonFinite);
}

TEST(Codecs, MissionStatusCarriesTheNewTerminationsAndTheirDetail) {
  MissionStatusMsg ms;
  ms.state = nav::MissionState::kTerminatedNotFound;
  ms.target_count = 1;
  ms.termination = nav::TerminationReason::kConstraintNotSatisfied;
  ms.termination_detail = "not_found: constraint not satisfied (level 0.81, peak 0.42)";
  const MissionStatusMsg r = roundTrip<MissionStatusCodec>(ms);
  EXPECT_EQ(r.termination, nav::TerminationReason::kConstraintNotSatisfied);
  EXPECT_EQ(r.termination_detail, ms.termination_detail);

  ms.termination = nav::TerminationReason::kNotUnderstood;
  ms.termination_detail = "no object to search for";
  const MissionStatusMsg ru = roundTrip<MissionStatusCodec>(ms);
  EXPECT_EQ(ru.termination, nav::TerminationReason::kNotUnderstood);
  EXPECT_EQ(ru.termination_detail, "no object to search for");

  // At most 1024 bytes.
  ms.termination_detail.assign(1024, 'd');
  EXPECT_EQ(roundTrip<MissionStatusCodec>(ms).termination_detail.size(), 1024u);
  ms.termination_detail.push_back('d');
  MissionStatusCodec mc;
  EXPECT_FALSE(mc.encode(ms, [](const divnav_msg_MissionStatus&) { return Status::ok(); }));
}

}  // namespace
}  // namespace divnav::bridge
