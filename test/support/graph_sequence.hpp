#pragma once
/// The known input sequence the dataflow tests feed the core stages (in process and over DDS),
/// and the library computation they must reproduce bitwise.

#include <vector>

#include "divnav/map/map_config.hpp"
#include "synthetic_frames.hpp"

namespace divnav::testing {

inline constexpr int kSequenceDim = 16;

/// 128 x 128 cells at 0.1 m, kSequenceDim-d features.
BeliefMapConfig sequenceMap();
/// Frame k: a camera walking and turning in front of walls (frames overlap).
SyntheticFrame sequenceFrame(int k);
/// `count` deterministic unit query embeddings of kSequenceDim floats.
std::vector<float> sequenceQueries(int count);
/// S_comb of a Mapper (mapping/mapper.hpp: the first frame's footprint bonus included) over
/// frames 0..frames-1 for sequenceQueries(query_count).
std::vector<float> sequenceCombined(int frames, int query_count);

}  // namespace divnav::testing
