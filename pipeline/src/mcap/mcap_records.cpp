#include "divnav/mcap/mcap_records.hpp"

#include <zlib.h>

namespace divnav::mcap {

const char* compressionName(Compression c) noexcept {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) noexcept {
  // zlib's crc32 takes uInt lengths: in pieces for buffers over 4 GiB.
  uLong c = crc;
  while (size > 0) {
    const std::size_t n = size > (1u << 30) ? (1u << 30) : size;
    c = ::crc32(c, data, static_cast<uInt>(n));
    data += n;
    size -= n;
  }
  return static_cast<std::uint32_t>(c);
}

}  // namespace divnav::mcap
