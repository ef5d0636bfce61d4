#pragma once
/// @file instruction_msg.hpp
/// A new natural-language instruction to decompose (mission -> decompose).

#include <cstdint>
#include <string>

#include "divnav/dataflow/msg_header.hpp"
#include "divnav/language/decomposition.hpp"

namespace divnav::dataflow {

struct InstructionMsg {
  MsgHeader header;
  std::uint64_t query_id = 0;  ///< +1 per instruction; the QuerySet answering it carries the same.
  std::string text;            ///< Untrusted: the decompose stage sanitises it.
  /// Which targets of the decomposition go into Q (kPrimary: the OneMap baseline).
  QueryScope scope = QueryScope::kAll;
  /// Apply the non-proximity relations as map operators (issue 17, beyond the paper; false:
  /// DIV-Nav as published, which leaves them to validation). The decompose stage then encodes
  /// their related texts (QuerySetMsg::relation_texts) and the query stage applies them.
  bool apply_relations = true;
};

}  // namespace divnav::dataflow
