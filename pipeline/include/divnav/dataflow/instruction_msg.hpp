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
};

}  // namespace divnav::dataflow
