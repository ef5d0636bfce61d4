#include "divnav/mcap/mcap_writer.hpp"

#include <lz4frame.h>
#include <spdlog/spdlog.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "mcap_bytes.hpp"

namespace divnav::mcap {

using detail::Out;

Expected<std::unique_ptr<Writer>> Writer::open(const std::string& path,
                                               const WriterOptions& options) {
  if (options.chunk_size == 0) {
    return Status(ErrorCode::kInvalidArgument, "MCAP writer: chunk_size must be > 0");
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    return Status(ErrorCode::kIo, "cannot create '" + path + "': " + std::strerror(errno));
  }
  std::unique_ptr<Writer> w(new Writer(f, options));
  std::vector<std::uint8_t> head(kMagic, kMagic + sizeof kMagic);
  Out o(head);
  const std::size_t at = o.begin(static_cast<std::uint8_t>(Opcode::kHeader));
  o.str(options.profile);
  o.str(options.library);
  o.end(at);
  if (Status s = w->put(head); !s) return s;
  return w;
}

Writer::~Writer() {
  if (!closed_) {
    if (Status s = close(); !s) spdlog::error("MCAP writer: {}", s.toString());
  }
}

Status Writer::put(const std::vector<std::uint8_t>& bytes) {
  if (!failed_) return failed_;
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    failed_ = Status(ErrorCode::kIo, std::string("MCAP write failed: ") + std::strerror(errno));
    return failed_;
  }
  offset_ += bytes.size();
  return Status::ok();
}

namespace {

void schemaRecord(Out& o, const Schema& s) {
  const std::size_t at = o.begin(static_cast<std::uint8_t>(Opcode::kSchema));
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.u32(static_cast<std::uint32_t>(s.data.size()));
  o.bytes(s.data.data(), s.data.size());
  o.end(at);
}

void channelRecord(Out& o, const Channel& c) {
  const std::size_t at = o.begin(static_cast<std::uint8_t>(Opcode::kChannel));
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.strMap(c.metadata);
  o.end(at);
}

}  // namespace

Expected<std::uint16_t> Writer::addSchema(const std::string& name, const std::string& encoding,
                                          const std::vector<std::uint8_t>& data) {
  if (closed_) return Status(ErrorCode::kInvalidArgument, "MCAP writer is closed");
  for (const auto& [id, s] : schemas_) {
    if (s.name == name && s.encoding == encoding && s.data == data) return id;
  }
  if (schemas_.size() >= 65535) return Status(ErrorCode::kOutOfRange, "MCAP: too many schemas");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  Out o(chunk_);
  schemaRecord(o, s);
  schemas_.emplace(s.id, std::move(s));
  ++stats_.schema_count;
  return static_cast<std::uint16_t>(schemas_.size());
}

Expected<std::uint16_t> Writer::addChannel(std::uint16_t schema_id, const std::string& topic,
                                           const std::string& message_encoding,
                                           const std::map<std::string, std::string>& metadata) {
  if (closed_) return Status(ErrorCode::kInvalidArgument, "MCAP writer is closed");
  if (schema_id != 0 && schemas_.count(schema_id) == 0) {
    return Status(ErrorCode::kInvalidArgument,
                  "MCAP channel '" + topic + "': unknown schema id " + std::to_string(schema_id));
  }
  if (channels_.size() >= 65535) return Status(ErrorCode::kOutOfRange, "MCAP: too many channels");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding,
            metadata};
  Out o(chunk_);
  channelRecord(o, c);
  const std::uint16_t id = c.id;
  channels_.emplace(id, std::move(c));
  ++stats_.channel_count;
  return id;
}

Status Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                     std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (closed_) return Status(ErrorCode::kInvalidArgument, "MCAP writer is closed");
  if (!failed_) return failed_;
  if (channels_.count(channel_id) == 0) {
    return Status(ErrorCode::kInvalidArgument,
                  "MCAP message on unknown channel " + std::to_string(channel_id));
  }
  if (chunk_has_message_ && chunk_.size() + size + 31 > options_.chunk_size) {
    if (Status s = flushChunk(); !s) return s;
  }
  Out o(chunk_);
  const std::uint64_t record_at = chunk_.size();
  const std::size_t at = o.begin(static_cast<std::uint8_t>(Opcode::kMessage));
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  o.bytes(data, size);
  o.end(at);
  chunk_index_[channel_id].emplace_back(log_time, record_at);
  if (!chunk_has_message_) {
    chunk_start_ = chunk_end_ = log_time;
    chunk_has_message_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time;
  }
  ++stats_.message_count;
  stats_.message_start_time = std::min(stats_.message_start_time, log_time);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) return flushChunk();
  return Status::ok();
}

Status Writer::flushChunk() {
  if (chunk_.empty()) return Status::ok();
  const std::uint8_t* src = chunk_.data();
  std::size_t compressed_size = chunk_.size();
  const std::uint8_t* payload = src;
  if (options_.compression == Compression::kZstd) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed_.data(), compressed_.size(), src, chunk_.size(),
                                        options_.zstd_level);
    if (ZSTD_isError(n)) {
      return Status(ErrorCode::kInternal, std::string("zstd: ") + ZSTD_getErrorName(n));
    }
    compressed_size = n;
    payload = compressed_.data();
  } else if (options_.compression == Compression::kLz4) {
    compressed_.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
    const std::size_t n =
        LZ4F_compressFrame(compressed_.data(), compressed_.size(), src, chunk_.size(), nullptr);
    if (LZ4F_isError(n)) {
      return Status(ErrorCode::kInternal, std::string("lz4: ") + LZ4F_getErrorName(n));
    }
    compressed_size = n;
    payload = compressed_.data();
  }
  ChunkIndexEntry ci;
  ci.start_time = chunk_has_message_ ? chunk_start_ : 0;
  ci.end_time = chunk_has_message_ ? chunk_end_ : 0;
  ci.chunk_offset = offset_;
  ci.compressed_size = compressed_size;
  ci.uncompressed_size = chunk_.size();
  std::vector<std::uint8_t> rec;
  rec.reserve(compressed_size + 64);
  Out o(rec);
  const std::size_t at = o.begin(static_cast<std::uint8_t>(Opcode::kChunk));
  o.u64(ci.start_time);
  o.u64(ci.end_time);
  o.u64(chunk_.size());
  o.u32(crc32(chunk_.data(), chunk_.size()));
  o.str(compressionName(options_.compression));
  o.u64(compressed_size);
  o.bytes(payload, compressed_size);
  o.end(at);
  ci.chunk_length = rec.size();
  // The message indexes, one per channel of the chunk, right after it.
  std::uint64_t index_at = offset_ + rec.size();
  const std::size_t indexes_begin = rec.size();
  for (const auto& [channel, entries] : chunk_index_) {
    const std::size_t before = rec.size();
    const std::size_t r = o.begin(static_cast<std::uint8_t>(Opcode::kMessageIndex));
    o.u16(channel);
    o.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      o.u64(t);
      o.u64(off);
    }
    o.end(r);
    ci.index_offsets[channel] = index_at;
    index_at += rec.size() - before;
  }
  ci.index_length = rec.size() - indexes_begin;
  if (Status s = put(rec); !s) return s;
  chunk_indexes_.push_back(std::move(ci));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_message_ = false;
  return Status::ok();
}

Status Writer::close() {
  if (closed_) return failed_;
  closed_ = true;
  Status result = flushChunk();
  std::vector<std::uint8_t> tail;
  Out o(tail);
  {
    const std::size_t at = o.begin(static_cast<std::uint8_t>(Opcode::kDataEnd));
    o.u32(0);  // data section CRC: not computed
    o.end(at);
  }
  const std::uint64_t summary_start = offset_ + tail.size();
  std::vector<std::uint8_t> summary;
  Out so(summary);
  struct Group {
    Opcode op;
    std::uint64_t start = 0, length = 0;
  };
  std::vector<Group> groups;
  auto group = [&](Opcode op, const auto& emit) {
    const std::size_t before = summary.size();
    emit();
    if (summary.size() > before) {
      groups.push_back({op, summary_start + before, summary.size() - before});
    }
  };
  group(Opcode::kSchema, [&] {
    for (const auto& [id, s] : schemas_) schemaRecord(so, s);
  });
  group(Opcode::kChannel, [&] {
    for (const auto& [id, c] : channels_) channelRecord(so, c);
  });
  group(Opcode::kChunkIndex, [&] {
    for (const ChunkIndexEntry& ci : chunk_indexes_) {
      const std::size_t at = so.begin(static_cast<std::uint8_t>(Opcode::kChunkIndex));
      so.u64(ci.start_time);
      so.u64(ci.end_time);
      so.u64(ci.chunk_offset);
      so.u64(ci.chunk_length);
      so.u32(static_cast<std::uint32_t>(ci.index_offsets.size() * 10));
      for (const auto& [channel, off] : ci.index_offsets) {
        so.u16(channel);
        so.u64(off);
      }
      so.u64(ci.index_length);
      so.str(compressionName(options_.compression));
      so.u64(ci.compressed_size);
      so.u64(ci.uncompressed_size);
      so.end(at);
    }
  });
  group(Opcode::kStatistics, [&] {
    const std::size_t at = so.begin(static_cast<std::uint8_t>(Opcode::kStatistics));
    so.u64(stats_.message_count);
    so.u16(stats_.schema_count);
    so.u32(stats_.channel_count);
    so.u32(0);  // attachments
    so.u32(0);  // metadata
    so.u32(stats_.chunk_count);
    so.u64(stats_.message_start_time);
    so.u64(stats_.message_end_time);
    so.u32(static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [channel, n] : stats_.channel_message_counts) {
      so.u16(channel);
      so.u64(n);
    }
    so.end(at);
  });
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    const std::size_t at = so.begin(static_cast<std::uint8_t>(Opcode::kSummaryOffset));
    so.u8(static_cast<std::uint8_t>(g.op));
    so.u64(g.start);
    so.u64(g.length);
    so.end(at);
  }
  // Footer: the summary CRC covers the summary, the summary offsets and the footer up to it.
  so.u8(static_cast<std::uint8_t>(Opcode::kFooter));
  so.u64(20);
  so.u64(summary_start);
  so.u64(summary_offset_start);
  so.u32(crc32(summary.data(), summary.size()));
  so.bytes(kMagic, sizeof kMagic);
  tail.insert(tail.end(), summary.begin(), summary.end());
  if (Status s = put(tail); !s && result) result = s;
  if (std::fclose(file_) != 0 && result) {
    result = Status(ErrorCode::kIo, std::string("MCAP close failed: ") + std::strerror(errno));
  }
  file_ = nullptr;
  return result;
}

}  // namespace divnav::mcap
