#pragma once
// SIMULATION: the synthetic input stream of the `divnav` harnesses (bench latency, faults): a
// camera walking and turning in front of a wall 2-2.4 m away, hashed patch embeddings, and a set
// of hashed unit query embeddings. Deterministic: frame k is the same on every run.
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"
#include "divnav/dataflow/query_set_msg.hpp"

namespace divnav::cli {

struct SyntheticStreamShape {
  int width_px = 64;
  int height_px = 48;
  int patch_rows = 6;
  int patch_cols = 8;
  int feature_dim = 16;
  int queries = 3;
};

/// Query set 1: `queries` texts "thing" with unit embeddings.
void fillSyntheticQuerySet(const SyntheticStreamShape& shape, dataflow::QuerySetMsg& out);

/// Frame k (0-based) as source frame k + 1: observation, patch embeddings and camera pose. The
/// stamps are left to the caller (the moment the frame enters the graph).
void fillSyntheticFrame(const SyntheticStreamShape& shape, int k, dataflow::ObservationMsg& obs,
                        dataflow::PatchEmbeddingsMsg& patches, dataflow::PoseMsg& pose);

}  // namespace divnav::cli
