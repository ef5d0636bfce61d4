#pragma once
/// @file mcap_reader.hpp
/// Reads an MCAP file (mcap_records.hpp) from the start: every Schema, Channel and Message in the
/// data section, chunks decompressed (zstd, lz4 or none) and their CRC checked, messages in file
/// order. Records it does not use (attachments, metadata, indexes) are skipped. A malformed file
/// (bad magic, a record or field running past its end, a chunk whose size or CRC does not match,
/// an unknown compression, a message on a channel never defined) gives an error that says where,
/// never a crash. A file cut short (a recorder that crashed) is read up to its last whole record
/// and then reports it was truncated.

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/mcap/mcap_records.hpp"

namespace divnav::mcap {

class Reader {
 public:
  /// Opens `path` and reads the magic and the Header.
  static Expected<std::unique_ptr<Reader>> open(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& profile() const noexcept { return profile_; }
  const std::string& library() const noexcept { return library_; }

  /// The next message (true), the end of the data section (false), or an error. The schemas and
  /// channels seen so far are in schemas() / channels(); `out.data` is valid until the next call.
  Expected<bool> next(MessageView& out);

  const std::map<std::uint16_t, Schema>& schemas() const noexcept { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const noexcept { return channels_; }
  /// The Statistics record, once next() has returned false (if the file has a summary).
  const std::optional<Statistics>& statistics() const noexcept { return stats_; }

 private:
  explicit Reader(std::FILE* f) : file_(f) {}
  Status readRecord(std::uint8_t& op, std::vector<std::uint8_t>& body, bool& eof);
  Status handle(std::uint8_t op, const std::uint8_t* p, std::size_t n, bool in_chunk,
                MessageView* msg, bool* got_msg);
  Status openChunk(const std::uint8_t* p, std::size_t n);
  Status readSummary();

  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;  ///< File offset of the next record.
  std::string profile_, library_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> stats_;
  std::vector<std::uint8_t> record_;  ///< The current top-level record.
  std::vector<std::uint8_t> chunk_;   ///< The current chunk's records, decompressed.
  std::size_t chunk_pos_ = 0;
  bool in_chunk_ = false;
  bool done_ = false;
};

}  // namespace divnav::mcap
