#include "divnav/mcap/mcap_reader.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>

#include "mcap_bytes.hpp"

namespace divnav::mcap {

using detail::In;

namespace {

/// Larger records than this are refused (a corrupt length would otherwise allocate it).
constexpr std::uint64_t kMaxRecordBytes = 4ull << 30;

Status bad(const std::string& what) { return Status(ErrorCode::kInvalidArgument, "MCAP: " + what); }

}  // namespace

Expected<std::unique_ptr<Reader>> Reader::open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    return Status(ErrorCode::kIo, "cannot open '" + path + "': " + std::strerror(errno));
  }
  std::unique_ptr<Reader> r(new Reader(f));
  char magic[sizeof kMagic];
  if (std::fread(magic, 1, sizeof magic, f) != sizeof magic ||
      std::memcmp(magic, kMagic, sizeof magic) != 0) {
    return bad("'" + path + "' does not start with the MCAP magic (not an MCAP file)");
  }
  r->offset_ = sizeof magic;
  std::uint8_t op = 0;
  bool eof = false;
  if (Status s = r->readRecord(op, r->record_, eof); !s) return s;
  if (eof || op != static_cast<std::uint8_t>(Opcode::kHeader)) {
    return bad("'" + path + "': the first record is not a Header");
  }
  In in(r->record_.data(), r->record_.size(), "Header");
  r->profile_ = in.str("profile");
  r->library_ = in.str("library");
  if (!in.ok()) return in.status();
  return r;
}

Reader::~Reader() {
  if (file_ != nullptr) std::fclose(file_);
}

Status Reader::readRecord(std::uint8_t& op, std::vector<std::uint8_t>& body, bool& eof) {
  eof = false;
  std::uint8_t head[9];
  const std::size_t got = std::fread(head, 1, sizeof head, file_);
  if (got == 0) {
    eof = true;
    return Status::ok();
  }
  if (got != sizeof head) {
    return bad("truncated at byte " + std::to_string(offset_) + " (a record header cut short)");
  }
  op = head[0];
  std::uint64_t len = 0;
  for (int i = 0; i < 8; ++i) len |= static_cast<std::uint64_t>(head[1 + i]) << (8 * i);
  if (len > kMaxRecordBytes) {
    return bad("record at byte " + std::to_string(offset_) + " claims " + std::to_string(len) +
               " bytes");
  }
  body.resize(static_cast<std::size_t>(len));
  if (len > 0 && std::fread(body.data(), 1, body.size(), file_) != body.size()) {
    return bad("truncated at byte " + std::to_string(offset_) + ": a record of " +
               std::to_string(len) + " bytes is cut short (the recorder did not finish)");
  }
  offset_ += sizeof head + len;
  return Status::ok();
}

Status Reader::openChunk(const std::uint8_t* p, std::size_t n) {
  In in(p, n, "Chunk");
  (void)in.u64();  // message_start_time
  (void)in.u64();  // message_end_time
  const std::uint64_t uncompressed_size = in.u64();
  const std::uint32_t crc = in.u32();
  const std::string compression = in.str("compression");
  std::size_t size = 0;
  const std::uint8_t* records = in.lenBytes(true, size, "records");
  if (!in.ok()) return in.status();
  if (uncompressed_size > kMaxRecordBytes)
    return bad("chunk claims too large an uncompressed size");
  chunk_.resize(static_cast<std::size_t>(uncompressed_size));
  if (compression.empty()) {
    if (size != uncompressed_size) return bad("uncompressed chunk size does not match");
    if (size > 0) std::memcpy(chunk_.data(), records, size);
  } else if (compression == "zstd") {
    const std::size_t out = ZSTD_decompress(chunk_.data(), chunk_.size(), records, size);
    if (ZSTD_isError(out)) return bad(std::string("zstd chunk: ") + ZSTD_getErrorName(out));
    if (out != uncompressed_size) return bad("zstd chunk decompressed to the wrong size");
  } else if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      return Status(ErrorCode::kInternal, "lz4: cannot make a decompression context");
    }
    std::size_t out_total = 0, in_total = 0;
    std::size_t ret = 1;
    while (ret != 0 && in_total < size) {
      std::size_t out_n = chunk_.size() - out_total;
      std::size_t in_n = size - in_total;
      ret = LZ4F_decompress(ctx, chunk_.data() + out_total, &out_n, records + in_total, &in_n,
                            nullptr);
      if (LZ4F_isError(ret)) break;
      out_total += out_n;
      in_total += in_n;
      if (out_n == 0 && in_n == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(ret)) return bad(std::string("lz4 chunk: ") + LZ4F_getErrorName(ret));
    if (ret != 0 || out_total != uncompressed_size) {
      return bad("lz4 chunk decompressed to the wrong size");
    }
  } else {
    return bad("chunk compression '" + compression + "' is not supported (zstd, lz4 or none)");
  }
  if (crc != 0 && crc32(chunk_.data(), chunk_.size()) != crc) {
    return bad("chunk CRC mismatch (corrupt chunk ending at byte " + std::to_string(offset_) + ")");
  }
  chunk_pos_ = 0;
  in_chunk_ = true;
  return Status::ok();
}

Status Reader::handle(std::uint8_t op, const std::uint8_t* p, std::size_t n, bool in_chunk,
                      MessageView* msg, bool* got_msg) {
  switch (static_cast<Opcode>(op)) {
    case Opcode::kSchema: {
      In in(p, n, "Schema");
      Schema s;
      s.id = in.u16();
      s.name = in.str("name");
      s.encoding = in.str("encoding");
      std::size_t size = 0;
      const std::uint8_t* d = in.lenBytes(false, size, "data");
      if (!in.ok()) return in.status();
      if (s.id == 0) return Status::ok();  // invalid per spec: ignored
      s.data.assign(d, d + size);
      schemas_[s.id] = std::move(s);
      return Status::ok();
    }
    case Opcode::kChannel: {
      In in(p, n, "Channel");
      Channel c;
      c.id = in.u16();
      c.schema_id = in.u16();
      c.topic = in.str("topic");
      c.message_encoding = in.str("message_encoding");
      c.metadata = in.strMap("metadata");
      if (!in.ok()) return in.status();
      if (c.schema_id != 0 && schemas_.count(c.schema_id) == 0) {
        return bad("channel '" + c.topic + "' names schema " + std::to_string(c.schema_id) +
                   " before it is defined");
      }
      channels_[c.id] = std::move(c);
      return Status::ok();
    }
    case Opcode::kMessage: {
      In in(p, n, "Message");
      msg->channel_id = in.u16();
      msg->sequence = in.u32();
      msg->log_time = in.u64();
      msg->publish_time = in.u64();
      msg->data = in.rest(msg->size);
      if (!in.ok()) return in.status();
      if (channels_.count(msg->channel_id) == 0) {
        return bad("message on channel " + std::to_string(msg->channel_id) +
                   " before the channel is defined");
      }
      *got_msg = true;
      return Status::ok();
    }
    case Opcode::kChunk:
      if (in_chunk) return bad("a chunk inside a chunk");
      return openChunk(p, n);
    case Opcode::kHeader:
    case Opcode::kFooter:
      return bad("a Header or Footer in the data section");
    default:
      return Status::ok();  // indexes, attachments, metadata, unknown: not needed here
  }
}

Status Reader::readSummary() {
  // After Data End: the summary (its Statistics), the summary offsets, the footer, the magic.
  for (;;) {
    std::uint8_t op = 0;
    bool eof = false;
    if (Status s = readRecord(op, record_, eof); !s) return s;
    if (eof) return bad("no Footer at the end of the file");
    if (op == static_cast<std::uint8_t>(Opcode::kFooter)) break;
    if (op == static_cast<std::uint8_t>(Opcode::kStatistics)) {
      In in(record_.data(), record_.size(), "Statistics");
      Statistics st;
      st.message_count = in.u64();
      st.schema_count = in.u16();
      st.channel_count = in.u32();
      (void)in.u32();  // attachments
      (void)in.u32();  // metadata
      st.chunk_count = in.u32();
      st.message_start_time = in.u64();
      st.message_end_time = in.u64();
      std::size_t size = 0;
      const std::uint8_t* m = in.lenBytes(false, size, "channel_message_counts");
      if (!in.ok()) return in.status();
      In counts(m, size, "Statistics");
      while (counts.ok() && counts.remaining() > 0) {
        const std::uint16_t ch = counts.u16();
        st.channel_message_counts[ch] = counts.u64();
      }
      if (!counts.ok()) return counts.status();
      stats_ = std::move(st);
    }
  }
  char magic[sizeof kMagic];
  if (std::fread(magic, 1, sizeof magic, file_) != sizeof magic ||
      std::memcmp(magic, kMagic, sizeof magic) != 0) {
    return bad("the file does not end with the MCAP magic");
  }
  return Status::ok();
}

Expected<bool> Reader::next(MessageView& out) {
  for (;;) {
    if (done_) return false;
    if (in_chunk_) {
      if (chunk_pos_ >= chunk_.size()) {
        in_chunk_ = false;
        continue;
      }
      if (chunk_.size() - chunk_pos_ < 9) return bad("a record inside a chunk is cut short");
      const std::uint8_t op = chunk_[chunk_pos_];
      std::uint64_t len = 0;
      for (int i = 0; i < 8; ++i) {
        len |= static_cast<std::uint64_t>(chunk_[chunk_pos_ + 1 + i]) << (8 * i);
      }
      if (len > chunk_.size() - chunk_pos_ - 9) return bad("a record runs past its chunk");
      const std::uint8_t* body = chunk_.data() + chunk_pos_ + 9;
      chunk_pos_ += 9 + static_cast<std::size_t>(len);
      bool got = false;
      if (Status s = handle(op, body, static_cast<std::size_t>(len), true, &out, &got); !s) {
        return s;
      }
      if (got) return true;
      continue;
    }
    std::uint8_t op = 0;
    bool eof = false;
    if (Status s = readRecord(op, record_, eof); !s) return s;
    if (eof)
      return bad("truncated: the data section has no Data End (the recorder did not finish)");
    if (op == static_cast<std::uint8_t>(Opcode::kDataEnd)) {
      done_ = true;
      if (Status s = readSummary(); !s) return s;
      return false;
    }
    bool got = false;
    if (Status s = handle(op, record_.data(), record_.size(), false, &out, &got); !s) return s;
    if (got) return true;
  }
}

}  // namespace divnav::mcap
