#pragma once
/// @file mcap_writer.hpp
/// Writes an MCAP file (mcap_records.hpp): schemas and channels as they are added, messages into
/// chunks of about `chunk_size` uncompressed bytes, each compressed and followed by its message
/// indexes; close() writes the summary and footer. A file whose writer never reached close()
/// (a crash) is still readable from the start by a linear reader up to its last whole chunk.
/// Not thread-safe: one thread writes.

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/mcap/mcap_records.hpp"

namespace divnav::mcap {

struct WriterOptions {
  std::string profile;  ///< "ros2" when every channel is a ROS 2 one; "" otherwise.
  std::string library = "divnav";
  Compression compression = Compression::kZstd;
  std::size_t chunk_size = 1 << 20;  ///< Uncompressed bytes per chunk (a bigger message: alone).
  int zstd_level = 3;
};

class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and the Header.
  static Expected<std::unique_ptr<Writer>> open(const std::string& path,
                                                const WriterOptions& options);
  ~Writer();  ///< close() if not closed (errors logged, not reported).
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Returns the schema's id (1, 2, ...). The same name, encoding and data again: the same id.
  Expected<std::uint16_t> addSchema(const std::string& name, const std::string& encoding,
                                    const std::vector<std::uint8_t>& data);
  /// Returns the channel's id (0, 1, ...). kInvalidArgument for an unknown schema id.
  Expected<std::uint16_t> addChannel(std::uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata = {});
  /// Appends one message. kInvalidArgument for an unknown channel; kIo once writing failed.
  Status write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
               std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);
  /// Writes the last chunk, Data End, the summary and the footer; closes the file.
  Status close();

  const Statistics& statistics() const noexcept { return stats_; }
  /// Bytes written to the file so far.
  std::uint64_t bytesWritten() const noexcept { return offset_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time = 0, end_time = 0, chunk_offset = 0, chunk_length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0, compressed_size = 0, uncompressed_size = 0;
  };
  Writer(std::FILE* f, WriterOptions options) : file_(f), options_(std::move(options)) {}
  Status put(const std::vector<std::uint8_t>& bytes);
  Status flushChunk();

  std::FILE* file_ = nullptr;
  WriterOptions options_;
  Status failed_ = Status::ok();
  std::uint64_t offset_ = 0;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  Statistics stats_;
  // The open chunk: its records, uncompressed, and per channel (log_time, offset in them).
  std::vector<std::uint8_t> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_message_ = false;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<std::uint8_t> compressed_;  ///< Reused between chunks.
  bool closed_ = false;
};

}  // namespace divnav::mcap
