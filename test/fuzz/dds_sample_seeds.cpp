// Writes the seed corpus of dds_sample_fuzz: one small valid message per topic type, encoded by
// its bridge codec and serialised by Cyclone (dds_stream_write), little- and big-endian, in the
// target's input format (dds_sample_fuzz.cpp). Not part of the test suite; rerun it when a topic
// type changes:  build/test/fuzz/dds_sample_seeds test/fuzz/corpus/dds_sample
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "dds/ddsi/ddsi_cdrstream.h"
#include "dds_sample_codec.hpp"

namespace {

using namespace divnav;
using namespace divnav::dataflow;
namespace fs = std::filesystem;

template <typename Codec>
typename Codec::Msg example();

template <>
ObservationMsg example<bridge::ObservationCodec>() {
  ObservationMsg o;
  o.header = MsgHeader{123, 7, 9, 456};
  o.width_px = 4;
  o.height_px = 3;
  o.depth_m.assign(12, 1.5f);
  o.depth_m[3] = std::nanf("");
  o.rgb.assign(36, 9);
  o.labels.assign(12, 4);
  o.intrinsics = CameraIntrinsics::fromHorizontalFov(4, 3, 90.0);
  o.T_W_C(0, 3) = 1.25;
  return o;
}
template <>
PoseMsg example<bridge::PoseCodec>() {
  PoseMsg p;
  p.header.source_seq = 12;
  p.T_W_C.block<3, 1>(0, 3) = Eigen::Vector3d(1.5, -2.0, 0.88);
  return p;
}
template <>
PatchEmbeddingsMsg example<bridge::PatchEmbeddingsCodec>() {
  PatchEmbeddingsMsg m;
  m.rows = 2;
  m.cols = 2;
  m.dim = 3;
  m.data.assign(12, 0.5f);
  return m;
}
template <>
CellMeasurementsMsg example<bridge::CellMeasurementsCodec>() {
  CellMeasurementsMsg m;
  m.grid_size_x = 10;
  m.grid_size_y = 8;
  m.cell_size_m = 0.1;
  m.cells.feature_dim = 2;
  for (int i = 0; i < 6; ++i) {
    m.cells.cell_index.push_back(static_cast<std::uint32_t>(i * 3));
    m.cells.precision.push_back(0.5f + static_cast<float>(i));
    m.cells.obstacle.push_back(static_cast<float>(i % 2));
    m.cells.obstacle_weight.push_back(1.0f);
    for (int k = 0; k < 2; ++k) m.cells.features.push_back(0.01f * static_cast<float>(i + k));
  }
  return m;
}
template <>
MapTileMsg example<bridge::MapTileCodec>() {
  MapTileMsg t;
  t.tile_index = 5;
  t.grid_size_x = t.grid_size_y = 64;
  t.cell_size_m = 0.1;
  t.feature_dim = 1;
  t.map_epoch = 1;
  t.tile.tile_x = 1;
  t.tile.tile_y = 1;
  t.tile.precision.assign(256, 2.0f);
  t.tile.checked_precision.assign(256, 1.0f);
  t.tile.obstacle.assign(256, 0.0f);
  t.tile.features_f32.assign(256, 0.25f);
  t.tile.version = 42;
  return t;
}
template <>
LayersMsg example<bridge::LayersCodec>() {
  LayersMsg l;
  l.layers.size_x = 4;
  l.layers.size_y = 3;
  for (auto* v : {&l.layers.observed, &l.layers.explored, &l.layers.checked, &l.layers.occupied,
                  &l.layers.navigable}) {
    v->assign(12, 1);
  }
  l.query_id = 3;
  l.cell_size_m = 0.1;
  return l;
}
template <>
QuerySetMsg example<bridge::QuerySetCodec>() {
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
  return q;
}
MapWindowMsg window(int layers) {
  MapWindowMsg w;
  w.query_id = 2;
  w.grid_size_x = 10;
  w.grid_size_y = 8;
  w.window = CellWindow{2, 3, 4, 2};
  w.layers = layers;
  w.alpha = 0.9f;
  w.values.assign(static_cast<std::size_t>(8 * layers), 0.5f);
  return w;
}
template <>
MapWindowMsg example<bridge::SimilarityCodec>() {
  return window(2);
}
template <>
MapWindowMsg example<bridge::CombinedCodec>() {
  MapWindowMsg w = window(1);
  w.full = true;
  return w;
}
template <>
CandidatesMsg example<bridge::CandidatesCodec>() {
  CandidatesMsg c;
  c.items.push_back(
      nav::NavCandidate{nav::CandidateSource::kCluster, CellIndex{3, 4}, 1.0, 2.0, 0.7f, 12});
  c.chosen_index = 0;
  return c;
}
template <>
PathMsg example<bridge::PathCodec>() {
  PathMsg path;
  path.query_id = 3;
  path.has_goal = true;
  path.goal_is_object = true;
  path.goal = {4.5, -1.25};
  path.waypoints = {{0.0, 0.0}, {0.1, 0.1}, {0.2, 0.1}};
  path.cost = 0.4;
  path.length_m = 0.34;
  path.plan_error = nav::PlanError::kGoalOccupied;
  return path;
}
template <>
ActionMsg example<bridge::ActionCodec>() {
  ActionMsg a;
  a.kind = ActionKind::kTurnLeft;
  a.action_id = 5;
  return a;
}
template <>
DetectionsMsg example<bridge::DetectionsCodec>() {
  DetectionsMsg d;
  DetectionItem item;
  item.detection.label = "chair";
  item.detection.score = 0.8f;
  item.detection.box = PixelBox{1, 2, 3, 4};
  item.has_position = true;
  item.position_W[2] = 0.5;
  d.items.push_back(item);
  return d;
}
template <>
InstructionMsg example<bridge::InstructionCodec>() {
  InstructionMsg i;
  i.text = "find a chair";
  i.scope = QueryScope::kPrimary;
  return i;
}
template <>
ValidationRequestMsg example<bridge::ValidationRequestCodec>() {
  ValidationRequestMsg v;
  v.instruction = "find the cup";
  v.width_px = 2;
  v.height_px = 2;
  v.rgb.assign(12, 100);
  v.decomposition.primary = "cup";
  v.decomposition.targets.push_back({"cup", TargetKind::kExplicit, true, "", true, {}});
  return v;
}
template <>
ValidationResultMsg example<bridge::ValidationResultCodec>() {
  ValidationResultMsg v;
  v.ok = true;
  v.reason = "fine";
  v.latency_ns = 77;
  return v;
}
template <>
MissionStatusMsg example<bridge::MissionStatusCodec>() {
  MissionStatusMsg ms;
  ms.state = nav::MissionState::kTerminatedNotFound;
  ms.target_count = 3;
  ms.termination = nav::TerminationReason::kNoCandidates;
  return ms;
}
template <>
GroundTruthMsg example<bridge::GroundTruthCodec>() {
  GroundTruthMsg g;
  g.targets.push_back(GroundTruthTarget{"the cup", "simple", 9, {1, 2, 3}});
  return g;
}

struct WriteSeed {
  fs::path dir;
  int index;
  int written = 0;

  void put(std::vector<char>& file, const dds_topic_descriptor_t& desc, const void* sample,
           bool big_endian) {
    dds_ostream_t os;
    dds_ostream_init(&os, 0, fuzz::kXcdr1);
    (void)dds_stream_write_with_byte_order(&os, static_cast<const char*>(sample), desc.m_ops,
                                           big_endian ? DDSRT_BOSEL_BE : DDSRT_BOSEL_LE);
    if (os.m_index > 0xFFFF) {
      std::fprintf(stderr, "sample of %u bytes: too large for a seed\n", os.m_index);
      std::exit(1);
    }
    file.push_back(static_cast<char>(os.m_index & 0xFF));
    file.push_back(static_cast<char>(os.m_index >> 8));
    file.insert(file.end(), os.m_buffer, os.m_buffer + os.m_index);
    dds_ostream_fini(&os);
  }

  template <typename Codec>
  void operator()(const dds_topic_descriptor_t& desc, const char* name) {
    for (bool big_endian : {false, true}) {
      std::vector<char> file = {static_cast<char>(index), static_cast<char>(big_endian)};
      if constexpr (std::is_same_v<Codec, fuzz::HealthDecoder>) {
        divnav_msg_StageHealth h{};
        std::snprintf(h.stage, sizeof h.stage, "query");
        std::snprintf(h.process, sizeof h.process, "robot");
        h.state = divnav_msg_STAGE_RUNNING;
        h.ticks = 10;
        h.period_ns = 100000000;
        put(file, desc, &h, big_endian);
      } else {
        Codec codec = [] {
          if constexpr (std::is_same_v<Codec, bridge::CellMeasurementsCodec>) {
            return Codec(4);  // several chunks
          } else {
            return Codec();
          }
        }();
        const Status s = codec.encode(example<Codec>(), [&](const typename Codec::Idl& sample) {
          put(file, desc, &sample, big_endian);
          return Status::ok();
        });
        if (!s) {
          std::fprintf(stderr, "%s: %s\n", name, s.toString().c_str());
          std::exit(1);
        }
      }
      const fs::path path = dir / (std::string(name) + (big_endian ? "-be" : "-le") + ".bin");
      std::ofstream(path, std::ios::binary)
          .write(file.data(), static_cast<std::streamsize>(file.size()));
      ++written;
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  fs::create_directories(argv[1]);
  int written = 0;
  for (int i = 0; i < fuzz::kTopicTypes; ++i) {
    WriteSeed w{argv[1], i};
    fuzz::withTopicType(i, w);
    written += w.written;
  }
  std::printf("%d seed files in %s\n", written, argv[1]);
  return 0;
}
