// Codecs without DDS: every message type survives encode -> decode unchanged; bad samples are
// refused with an error naming the problem; CellMeasurements are chunked and reassembled.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "divnav/bridge/codecs.hpp"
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
    ms.termination = static_cast<nav::TerminationReason>(v % 4);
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
