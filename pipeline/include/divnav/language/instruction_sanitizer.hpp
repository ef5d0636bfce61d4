#pragma once
/// @file instruction_sanitizer.hpp
/// Instructions are untrusted input: bounded length, valid UTF-8, no control characters.

#include <cstddef>
#include <string>
#include <string_view>

#include "divnav/core/status.hpp"

namespace divnav {

struct SanitizeConfig {
  /// Longest instruction accepted, in bytes of the sanitised UTF-8 text.
  std::size_t max_instruction_bytes = 1024;
};

/// Returns the instruction with: C0/C1 control characters, DEL, bidirectional overrides and
/// zero-width characters removed (tab, CR and LF become a space); runs of white space collapsed
/// to one space; leading and trailing space trimmed.
/// Errors (kInvalidArgument, nothing returned): invalid UTF-8 (including overlong forms and
/// surrogates), empty after sanitising, longer than `max_instruction_bytes` after sanitising, or
/// raw input longer than 4 * max_instruction_bytes + 64 (refused before it is scanned).
/// Thread safe.
Expected<std::string> sanitizeInstruction(std::string_view raw, const SanitizeConfig& config = {});

}  // namespace divnav
