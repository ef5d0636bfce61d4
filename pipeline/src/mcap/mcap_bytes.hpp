#pragma once
// Little-endian field encoding and bounds-checked decoding for the MCAP records (private).
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::mcap::detail {

class Out {
 public:
  explicit Out(std::vector<std::uint8_t>& buf) : b_(buf) {}
  void u8(std::uint8_t v) { b_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void strMap(const std::map<std::string, std::string>& m) {
    std::uint64_t n = 0;
    for (const auto& [k, v] : m) n += 8 + k.size() + v.size();
    u32(static_cast<std::uint32_t>(n));
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
  }
  /// Starts a record: opcode and a length placeholder; end() fills the length in.
  std::size_t begin(std::uint8_t op) {
    u8(op);
    const std::size_t at = b_.size();
    u64(0);
    return at;
  }
  void end(std::size_t at) {
    std::uint64_t len = b_.size() - at - 8;
    for (int i = 0; i < 8; ++i) b_[at + i] = static_cast<std::uint8_t>(len >> (8 * i));
  }
  std::size_t size() const { return b_.size(); }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& b_;
};

/// Reads fields from [p, p+n); the first field that runs past the end sets an error naming
/// `what` and the field, and every later read returns zeros.
class In {
 public:
  In(const std::uint8_t* p, std::size_t n, const char* what) : p_(p), n_(n), what_(what) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1, "uint8")); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2, "uint16")); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4, "uint32")); }
  std::uint64_t u64() { return le(8, "uint64"); }
  std::string str(const char* field) {
    const std::uint32_t len = u32();
    if (!need(len, field)) return {};
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  /// A uint32- (or uint64-) length-prefixed byte field: its start and size.
  const std::uint8_t* lenBytes(bool wide, std::size_t& size, const char* field) {
    const std::uint64_t len = wide ? u64() : u32();
    if (!need(len, field)) {
      size = 0;
      return nullptr;
    }
    const std::uint8_t* at = p_ + pos_;
    pos_ += static_cast<std::size_t>(len);
    size = static_cast<std::size_t>(len);
    return at;
  }
  std::map<std::string, std::string> strMap(const char* field) {
    std::map<std::string, std::string> m;
    std::size_t size = 0;
    const std::uint8_t* at = lenBytes(false, size, field);
    if (at == nullptr) return m;
    In sub(at, size, what_);
    while (sub.ok() && sub.remaining() > 0) {
      std::string k = sub.str(field);
      std::string v = sub.str(field);
      m.emplace(std::move(k), std::move(v));
    }
    if (!sub.ok()) fail(field);
    return m;
  }
  const std::uint8_t* rest(std::size_t& size) {
    size = n_ - pos_;
    const std::uint8_t* at = p_ + pos_;
    pos_ = n_;
    return at;
  }
  std::size_t remaining() const { return n_ - pos_; }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  Status status() const {
    return ok() ? Status::ok() : Status(ErrorCode::kInvalidArgument, error_);
  }

 private:
  bool need(std::uint64_t len, const char* field) {
    if (!ok()) return false;
    if (len > n_ - pos_) {
      fail(field);
      return false;
    }
    return true;
  }
  void fail(const char* field) {
    if (error_.empty()) {
      error_ = std::string("MCAP ") + what_ + " record: field '" + field + "' runs past its end";
    }
    pos_ = n_;
  }
  std::uint64_t le(int bytes, const char* field) {
    if (!need(static_cast<std::uint64_t>(bytes), field)) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p_[pos_ + i]) << (8 * i);
    pos_ += static_cast<std::size_t>(bytes);
    return v;
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  const char* what_;
  std::string error_;
};

}  // namespace divnav::mcap::detail
