#pragma once
// The five core stages on one Bus in lockstep, with a sensor, a decomposer stand-in and a
// combined-map reader around them (shared by the graph tests).
#include <memory>
#include <stdexcept>
#include <vector>

#include "divnav/dataflow/lockstep_executor.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/graph/blend_stage.hpp"
#include "divnav/graph/integrate_stage.hpp"
#include "divnav/graph/query_stage.hpp"
#include "divnav/graph/select_stage.hpp"
#include "divnav/graph/update_stage.hpp"
#include "graph_sequence.hpp"
#include "synthetic_frames.hpp"

namespace divnav::graph::testing {

using namespace dataflow;

inline constexpr int kDim = divnav::testing::kSequenceDim;

/// A loan the test needs (the pools here are never exhausted; throwing keeps GCC's null analysis
/// quiet).
template <typename T>
T& must(Loan<T>& l) {
  if (!l) throw std::runtime_error("pool exhausted");
  return *l;
}

BeliefMapConfig smallMap();
UpdateStageConfig updateConfig(const std::string& checkpoint);
SelectStageConfig selectConfig();
/// Frame k of a camera walking and turning in front of walls (frames overlap).
divnav::testing::SyntheticFrame frame(int k);
std::vector<float> queryEmbeddings(int count);
void fillObservation(const divnav::testing::SyntheticFrame& f, std::uint64_t seq,
                     ObservationMsg& o);
void fillPatches(const divnav::testing::SyntheticFrame& f, std::uint64_t seq,
                 PatchEmbeddingsMsg& p);

/// Where S_comb is blended: in the query stage (the product graph) or by a blend stage of its
/// own (query combine: false; a deployment that blends elsewhere).
enum class Blending { kInQuery, kBlendStage };

struct Graph {
  /// `checkpoint`: the update stage's checkpoint folder (empty: none).
  /// `relations`: the query stage's relation operators (issue 17).
  explicit Graph(int query_count, const std::string& checkpoint = "",
                 Blending blending = Blending::kInQuery,
                 const RelationOperatorConfig& relations = {});
  /// The core stages in tick order (integrate, update, query, [blend,] select).
  std::vector<Stage*> stages();
  void publishQuery(int count);
  void publishFrame(int k, std::uint64_t seq);
  void publishFrame(int k) { publishFrame(k, static_cast<std::uint64_t>(k) + 1); }
  void step();
  /// publishFrame(k) and step() for k in [first, last).
  void runFrames(int first, int last);

  runtime::SimulatedClock clock{0};
  Bus bus;
  IntegrateStage integrate;
  std::unique_ptr<UpdateStage> update;
  std::unique_ptr<QueryStage> query;
  std::unique_ptr<BlendStage> blend;  ///< Only with Blending::kBlendStage.
  SelectStage select;
  LockstepExecutor exec;
  std::vector<float> queries;
  Publisher<ObservationMsg> obs;
  Publisher<PoseMsg> pose;  ///< The camera pose of every frame (what select steers by).
  Publisher<PatchEmbeddingsMsg> patches;
  Publisher<QuerySetMsg> qset;
  Subscription<MapWindowMsg> combined;
  Subscription<CandidatesMsg> candidates;
  std::vector<float> s_comb;
  std::uint64_t last_source_seq = 0;
};

}  // namespace divnav::graph::testing
