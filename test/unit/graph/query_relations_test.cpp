// The query stage with relations (issue 17, beyond the paper): the mapped non-proximity relations
// of a query set multiply S_comb by their factor maps, the relation texts' maps are computed but
// not blended, every combined window carries the satisfaction evidence, and a query set that is
// not understood stops the output. References: the operators of query/relation_operators.hpp
// applied by hand to the engine's own maps (which the core-stage tests check against the library).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core_graph_fixture.hpp"
#include "divnav/query/relation_operators.hpp"

namespace divnav::graph {
namespace {

using namespace dataflow;
using namespace graph::testing;

RelationOperatorConfig relationConfig() {
  RelationOperatorConfig c;
  c.threshold = 0.1f;  // the synthetic texts' similarities are small
  c.negative_containment_radius_m = 0.3f;
  return c;
}

/// Q = {"a"} (row 0 of the two sequence queries) and "not in b" with "b" (row 1) a relation text.
void publishRelationQuery(Graph& g, bool apply_relations, std::uint64_t id = 1) {
  Loan<QuerySetMsg> q = g.qset.loan();
  QuerySetMsg& m = must(q);
  m.query_id = id;
  m.texts = {"a"};
  m.embedding_dim = kDim;
  m.embeddings.assign(g.queries.begin(), g.queries.begin() + kDim);
  if (apply_relations) {
    m.relation_texts = {"b"};
    m.relation_embeddings.assign(g.queries.begin() + kDim, g.queries.begin() + 2 * kDim);
  }
  m.apply_relations = apply_relations;
  Decomposition& d = m.decomposition;
  d.instruction = "the a not in the b";
  d.primary = "a";
  d.query_set = {"a"};
  RelationConstraint r;
  r.kind = RelationKind::kNegativeContainment;
  r.relation = "not in";
  r.related = {"b"};
  d.relations = {r};
  g.qset.publish(std::move(q));
}

/// Publishes frames [first, last) and counts the combined windows of query `id`.
int windowsOfQuery(Graph& g, std::uint64_t id, int first, int last) {
  int n = 0;
  for (int k = first; k < last; ++k) {
    g.publishFrame(k);
    g.exec.step();
    while (auto m = g.combined.take()) n += m->query_id == id;
  }
  return n;
}

float maxOf(const std::vector<float>& v) { return *std::max_element(v.begin(), v.end()); }

TEST(QueryRelations, NegativeContainmentMultipliesSCombAndTheEvidenceSaysWhereItPeaks) {
  const RelationOperatorConfig rc = relationConfig();
  Graph g(2, "", Blending::kInQuery, rc);
  publishRelationQuery(g, true);
  g.runFrames(0, 8);
  const SimilarityEngine& e = g.query->engine();
  ASSERT_EQ(e.queryCount(), 2);
  ASSERT_EQ(e.blendedCount(), 1);
  const std::vector<float>& s_a = e.similarity(0);
  const std::vector<float>& s_b = e.similarity(1);
  ASSERT_EQ(e.combined(), s_a);  // one blended map: S_comb is S_a
  ASSERT_GT(maxOf(s_b), rc.threshold) << "the test needs cells of b above the threshold";

  // Reference: (R1) by hand through the library's operator.
  const GridGeometry& grid = smallMap().grid;
  const RelationGrid rg{grid.size_x, grid.size_y, static_cast<float>(grid.cell_size_m)};
  RelationScratch scratch;
  ASSERT_TRUE(scratch.reserve(rg.size_x, rg.size_y).isOk());
  std::vector<float> expected(s_a.size());
  ASSERT_TRUE(applyRelation(rg, RelationKind::kNegativeContainment, {s_b.data(), nullptr}, -1.0f,
                            rc, scratch, s_a.data(), expected.data())
                  .isOk());
  ASSERT_EQ(g.s_comb.size(), expected.size());
  int changed = 0;
  for (std::size_t c = 0; c < expected.size(); ++c) {
    ASSERT_EQ(g.s_comb[c], expected[c]) << "cell " << c;
    changed += expected[c] != s_a[c];
  }
  EXPECT_GT(changed, 10);  // the relation did something

  // The evidence: the primary's peak is the level; S_sat = S_a with the factor.
  const SatisfactionEvidence& ev = g.query->evidence();
  ASSERT_TRUE(ev.valid);
  ASSERT_EQ(ev.texts.size(), 2u);
  EXPECT_EQ(ev.texts[0].layer, 0);
  EXPECT_EQ(ev.texts[0].value, maxOf(s_a));
  EXPECT_EQ(s_a[static_cast<std::size_t>(ev.texts[0].cell)], ev.texts[0].value);
  EXPECT_EQ(ev.texts[1].layer, 1);
  EXPECT_EQ(ev.texts[1].value, maxOf(s_b));
  EXPECT_EQ(ev.level, maxOf(s_a));
  EXPECT_EQ(ev.peak, maxOf(expected));
  EXPECT_EQ(expected[static_cast<std::size_t>(ev.peak_cell)], ev.peak);
  EXPECT_LE(ev.peak, ev.level);
  for (const Stage* s : g.stages()) EXPECT_EQ(s->health().snapshot().rejected, 0u) << s->name();
}

TEST(QueryRelations, WithoutApplyRelationsTheQueryIsDivNavAsPublished) {
  Graph g(2, "", Blending::kInQuery, relationConfig());
  publishRelationQuery(g, false);
  g.runFrames(0, 8);
  const SimilarityEngine& e = g.query->engine();
  ASSERT_EQ(e.queryCount(), 1);
  EXPECT_EQ(g.s_comb, e.similarity(0));  // S_comb = S_a, untouched
  EXPECT_FALSE(g.query->evidence().valid);
}

TEST(QueryRelations, AQuerySetThatIsNotUnderstoodStopsTheOutputWithoutARejection) {
  Graph g(2, "", Blending::kInQuery, relationConfig());
  publishRelationQuery(g, true);
  g.runFrames(0, 3);
  {
    Loan<QuerySetMsg> q = g.qset.loan();
    QuerySetMsg& m = must(q);
    m = QuerySetMsg{};
    m.query_id = 2;
    m.decomposition.instruction = "my phone is dead where can i charge";
    m.decomposition.understood = false;
    m.decomposition.not_understood_reason = "no known object";
    ASSERT_TRUE(m.validate().isOk());
    g.qset.publish(std::move(q));
  }
  EXPECT_EQ(windowsOfQuery(g, 2, 3, 6), 0);
  EXPECT_EQ(g.query->health().snapshot().rejected, 0u);
  // The next understood set brings the output back.
  publishRelationQuery(g, true, 3);
  EXPECT_GT(windowsOfQuery(g, 3, 6, 8), 0);
}

}  // namespace
}  // namespace divnav::graph
