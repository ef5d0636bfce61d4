#pragma once
/// @file mcap_records.hpp
/// The records of an MCAP file (https://mcap.dev/spec, major version 0) that divnav writes and
/// reads: schemas, channels and messages, in chunks compressed with zstd or lz4, with the index
/// and summary records that let a reader such as Foxglove's seek. No C++ MCAP library is
/// packaged for Debian 12, so this writer and reader are the project's own, written from the
/// specification; they are tested against Foxglove's TypeScript implementation (@mcap/core,
/// test/node).
///
/// Layout written: magic, Header, data section (Chunk + its Message Index records, repeated),
/// Data End, summary (Schema, Channel, Chunk Index and Statistics groups), Summary Offset
/// records, Footer, magic. Numbers are little-endian; strings, arrays and maps carry a uint32 byte
/// length; times are uint64 nanoseconds (divnav writes CLOCK_REALTIME).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace divnav::mcap {

inline constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

enum class Compression { kNone, kZstd, kLz4 };
/// "" | "zstd" | "lz4", as the Chunk record names it.
const char* compressionName(Compression c) noexcept;

struct Schema {
  std::uint16_t id = 0;  ///< 1.. (0 is "no schema")
  std::string name;      ///< e.g. sensor_msgs/msg/Image (ros2msg) or divnav::msg::Observation
  std::string encoding;  ///< ros2msg | ros2idl | omgidl | ...
  std::vector<std::uint8_t> data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< cdr for every divnav channel
  std::map<std::string, std::string> metadata;
};

/// A message as read (its data points into the reader's buffer until the next call).
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

/// CRC-32 (IEEE 802.3, as zlib computes it), which MCAP uses for chunks and the summary.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0) noexcept;

}  // namespace divnav::mcap
