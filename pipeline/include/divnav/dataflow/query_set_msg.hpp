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
  /// The related texts of the mapped non-proximity relations that are not in Q (issue 17,
  /// beyond the paper): the query stage computes their similarity maps for the relation
  /// operators (query/relation_operators.hpp) and never blends them into S_comb. Empty for
  /// DIV-Nav-as-published (decompose `apply_relations: false`).
  std::vector<std::string> relation_texts;
  std::vector<float> relation_embeddings;  ///< relation_texts.size() x embedding_dim, unit norm.
  /// InstructionMsg::apply_relations of the instruction: the query stage applies the mapped
  /// relations of `decomposition.relations` to S_comb and computes the satisfaction evidence.
  bool apply_relations = false;
  Decomposition decomposition;  ///< The full decomposition (validation needs it).

  /// 1..16 texts (none when the decomposition is not understood: then no embeddings and no
  /// relation texts either), 0..16 relation texts, embeddings sized and finite with unit norm
  /// (1e-3).
  Status validate() const;
};

}  // namespace divnav::dataflow
