#include "divnav/language/instruction_sanitizer.hpp"

#include <cstdint>
#include <string>

namespace divnav {
namespace {

/// Decodes one UTF-8 code point at `i`; returns its length (0 if invalid).
std::size_t decodeUtf8(std::string_view s, std::size_t i, std::uint32_t& cp) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  if (b0 < 0x80) {
    cp = b0;
    return 1;
  }
  std::size_t len = 0;
  std::uint32_t min_cp = 0;
  if ((b0 & 0xE0) == 0xC0) {
    len = 2;
    cp = b0 & 0x1F;
    min_cp = 0x80;
  } else if ((b0 & 0xF0) == 0xE0) {
    len = 3;
    cp = b0 & 0x0F;
    min_cp = 0x800;
  } else if ((b0 & 0xF8) == 0xF0) {
    len = 4;
    cp = b0 & 0x07;
    min_cp = 0x10000;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3F);
  }
  if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return len;
}

bool isWhiteSpace(std::uint32_t cp) {
  return cp == ' ' || cp == '\t' || cp == '\n' || cp == '\r' || cp == 0x0B || cp == 0x0C ||
         cp == 0x85 || cp == 0xA0 || cp == 0x2028 || cp == 0x2029 || cp == 0x3000 ||
         (cp >= 0x2000 && cp <= 0x200A);
}

/// Characters removed outright: controls, DEL, C1 controls, zero-width and bidi controls, BOM.
bool isStripped(std::uint32_t cp) {
  if (cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F)) return true;
  if (cp >= 0x200B && cp <= 0x200F) return true;  // zero-width space/joiners, LRM, RLM
  if (cp >= 0x202A && cp <= 0x202E) return true;  // bidi embeddings and overrides
  if (cp >= 0x2066 && cp <= 0x2069) return true;  // bidi isolates
  return cp == 0xFEFF || cp == 0x2060 || cp == 0x061C;
}

}  // namespace

Expected<std::string> sanitizeInstruction(std::string_view raw, const SanitizeConfig& config) {
  // Bound the work before looking at the bytes: raw text more than four times over the limit is
  // refused outright, even if most of it would have been stripped.
  if (raw.size() > 4 * config.max_instruction_bytes + 64) {
    return Status(ErrorCode::kInvalidArgument,
                  "instruction is " + std::to_string(raw.size()) + " bytes; at most " +
                      std::to_string(config.max_instruction_bytes) + " are accepted");
  }
  std::string out;
  out.reserve(raw.size());
  bool pending_space = false;
  for (std::size_t i = 0; i < raw.size();) {
    std::uint32_t cp = 0;
    const std::size_t len = decodeUtf8(raw, i, cp);
    if (len == 0) {
      return Status(ErrorCode::kInvalidArgument,
                    "instruction is not valid UTF-8 (byte " + std::to_string(i) + ")");
    }
    if (isWhiteSpace(cp)) {
      pending_space = !out.empty();
    } else if (!isStripped(cp)) {
      if (pending_space) out.push_back(' ');
      pending_space = false;
      out.append(raw.substr(i, len));
    }
    i += len;
  }
  if (out.empty()) {
    return Status(ErrorCode::kInvalidArgument,
                  "instruction is empty after removing control "
                  "characters and white space");
  }
  if (out.size() > config.max_instruction_bytes) {
    return Status(ErrorCode::kInvalidArgument,
                  "instruction is " + std::to_string(out.size()) + " bytes; at most " +
                      std::to_string(config.max_instruction_bytes) + " are accepted");
  }
  return out;
}

}  // namespace divnav
