#include "core_graph_fixture.hpp"

#include <cmath>

namespace divnav::graph::testing {

BeliefMapConfig smallMap() { return divnav::testing::sequenceMap(); }
divnav::testing::SyntheticFrame frame(int k) { return divnav::testing::sequenceFrame(k); }
std::vector<float> queryEmbeddings(int count) { return divnav::testing::sequenceQueries(count); }

UpdateStageConfig updateConfig(const std::string& checkpoint) {
  UpdateStageConfig c;
  c.map = smallMap();
  c.checkpoint_path = checkpoint;
  c.checkpoint_every = 1;
  return c;
}

// A camera walking and turning in front of walls: frames overlap, so cells are fused repeatedly.

void fillObservation(const divnav::testing::SyntheticFrame& f, std::uint64_t seq,
                     ObservationMsg& o) {
  o.header.source_seq = seq;
  o.header.source_stamp_ns = static_cast<std::int64_t>(seq) * 625'000'000;
  o.width_px = f.input.depth.width_px;
  o.height_px = f.input.depth.height_px;
  o.depth_m = f.depth_m;
  o.rgb.assign(static_cast<std::size_t>(o.width_px) * o.height_px * 3, 128);
  o.labels.clear();
  o.intrinsics = f.input.intrinsics;
  o.T_W_C = f.input.T_W_C;
}

void fillPatches(const divnav::testing::SyntheticFrame& f, std::uint64_t seq,
                 PatchEmbeddingsMsg& p) {
  p.header.source_seq = seq;
  p.rows = f.input.patches.grid_rows;
  p.cols = f.input.patches.grid_cols;
  p.dim = f.input.patches.dim;
  p.data = f.patches;
}

SelectStageConfig selectConfig() {
  SelectStageConfig c;
  c.map = smallMap();
  return c;
}

QueryStageConfig queryConfig(Blending blending, const RelationOperatorConfig& relations) {
  QueryStageConfig c;
  c.relations = relations;
  c.map = smallMap();
  c.full_refresh_ticks = 0;
  c.combine = blending == Blending::kInQuery;
  return c;
}

Graph::Graph(int query_count, const std::string& checkpoint, Blending blending,
             const RelationOperatorConfig& relations)
    : integrate("integrate", IntegrateStageConfig{smallMap(), IntegrationConfig::simulation()}),
      update(std::move(*UpdateStage::create("update", updateConfig(checkpoint)))),
      query(std::move(*QueryStage::create("query", queryConfig(blending, relations)))),
      blend(blending == Blending::kBlendStage
                ? std::make_unique<BlendStage>("blend", BlendStageConfig{})
                : nullptr),
      select("select", selectConfig()),
      exec(clock, 625'000'000),
      queries(queryEmbeddings(query_count)) {
  obs =
      *bus.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind, "test");
  pose = *bus.advertise<PoseMsg>(topics::kPose.name, topics::kPose.kind, "test");
  patches = *bus.advertise<PatchEmbeddingsMsg>(topics::kPatchEmbeddings.name,
                                               topics::kPatchEmbeddings.kind, "test");
  qset = *bus.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "test");
  combined = *bus.subscribe<MapWindowMsg>(topics::kCombined.name, topics::kCombined.kind,
                                          Delivery::kQueue);
  candidates = *bus.subscribe<CandidatesMsg>(topics::kCandidates.name, topics::kCandidates.kind,
                                             Delivery::kLatest);
  for (Stage* s : stages()) {
    if (Status st = s->connect(bus); !st) throw std::runtime_error(st.message());
    exec.add(*s);
  }
  bus.freeze();
  if (Status st = exec.start(); !st) throw std::runtime_error(st.message());
}

std::vector<Stage*> Graph::stages() {
  std::vector<Stage*> out = {&integrate, update.get(), query.get()};
  if (blend) out.push_back(blend.get());
  out.push_back(&select);
  return out;
}

void Graph::publishQuery(int count) {
  Loan<QuerySetMsg> q = qset.loan();
  QuerySetMsg& m = must(q);
  m.query_id = 1;
  m.texts.assign(count, "thing");
  m.embedding_dim = kDim;
  m.embeddings = queries;
  qset.publish(std::move(q));
}

void Graph::publishFrame(int k, std::uint64_t seq) {
  const auto f = frame(k);
  Loan<ObservationMsg> o = obs.loan();
  fillObservation(f, seq, must(o));
  Loan<PoseMsg> p0 = pose.loan();
  must(p0).header = o->header;
  p0->T_W_C = o->T_W_C;
  obs.publish(std::move(o));
  pose.publish(std::move(p0));
  Loan<PatchEmbeddingsMsg> p = patches.loan();
  fillPatches(f, seq, must(p));
  patches.publish(std::move(p));
}

void Graph::runFrames(int first, int last) {
  for (int k = first; k < last; ++k) {
    publishFrame(k);
    step();
  }
}

void Graph::step() {
  exec.step();
  while (auto m = combined.take()) {
    if (!m->validate()) throw std::runtime_error("invalid combined-map window");
    applyWindow(*m, s_comb);
    last_source_seq = m->header.source_seq;
  }
}

}  // namespace divnav::graph::testing
