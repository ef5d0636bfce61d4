#pragma once
/// @file query_set_msg.hpp
/// The decomposed query set Q with its text embeddings (decompose -> query, update, mission,
/// validate). Target 0 is the primary target.

#include <cstdint>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/msg_header.hpp"
#include "divnav/language/decomposition.hpp"

namespace divnav::dataflow {

struct QuerySetMsg {
  MsgHeader header;
  std::uint64_t query_id = 0;  ///< +1 per new instruction; 0 = no query yet.
  std::string instruction;
  std::vector<std::string> texts;  ///< Q, primary first.
  int embedding_dim = 0;
  std::vector<float> embeddings;  ///< texts.size() x embedding_dim, unit norm.
  Decomposition decomposition;    ///< The full decomposition (validation needs it).

  /// 1..16 texts, embeddings sized and finite with unit norm (1e-3).
  Status validate() const;
};

}  // namespace divnav::dataflow
