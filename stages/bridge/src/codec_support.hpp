#pragma once
// Private to the codecs (codecs_*.cpp, one file per message family): bounded strings, finite
// checks, the raw bits of received enums, grid and window checks.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>

#include "DivNav.h"
#include "divnav/core/status.hpp"
#include "divnav/dataflow/map_window_msg.hpp"

namespace divnav::bridge::detail {

using dataflow::CellWindow;

/// The bits of an enum field of a received sample, read without loading the enum type: a sample
/// from the wire may hold any 32-bit value, and loading one outside the enumerators' range as the
/// (C) enum type is undefined behaviour (UBSan: "not a valid value for type").
template <typename E>
std::uint32_t enumBits(const E& field) noexcept {
  static_assert(std::is_enum_v<E> && sizeof(E) == sizeof(std::uint32_t));
  std::uint32_t raw = 0;
  std::memcpy(&raw, &field, sizeof raw);
  return raw;
}

inline Status err(ErrorCode code, const std::string& what) { return Status(code, what); }
inline Status sizeErr(const std::string& what) { return err(ErrorCode::kSizeMismatch, what); }

template <std::size_t N>
Status putStr(char (&dst)[N], const std::string& src, const char* field) {
  if (src.size() >= N) {
    return err(ErrorCode::kOutOfRange, std::string(field) + ": " + std::to_string(src.size()) +
                                           " characters, the IDL bound is " +
                                           std::to_string(N - 1));
  }
  std::memcpy(dst, src.data(), src.size());
  dst[src.size()] = '\0';
  return Status::ok();
}

template <std::size_t N>
std::string getStr(const char (&src)[N]) {
  return std::string(src, strnlen(src, N));
}

template <typename T>
Status finite(std::span<const T> v, const char* field) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return err(ErrorCode::kNonFinite,
                 std::string(field) + "[" + std::to_string(i) + "] is " + std::to_string(v[i]));
    }
  }
  return Status::ok();
}

inline Status finiteScalar(double v, const char* field) {
  if (!std::isfinite(v)) return err(ErrorCode::kNonFinite, std::string(field) + " is not finite");
  return Status::ok();
}

/// Grid of rows x cols cells, within the IDL bound, cell size finite and positive.
inline Status checkGrid(const divnav_msg_GridInfo& g, bool need_cell_size) {
  if (g.rows == 0 || g.cols == 0) return sizeErr("grid: zero rows or cols");
  if (static_cast<std::uint64_t>(g.rows) * g.cols > divnav_msg_kMaxMapCells) {
    return err(ErrorCode::kOutOfRange, "grid: " + std::to_string(g.rows) + " x " +
                                           std::to_string(g.cols) + " cells exceed the bound");
  }
  if (need_cell_size && !(std::isfinite(g.cell_size_m) && g.cell_size_m > 0.0)) {
    return err(ErrorCode::kNonFinite, "grid: cell_size_m must be finite and > 0");
  }
  return Status::ok();
}

template <typename W>
void toWindow(const CellWindow& w, W& out) {
  out.row_begin = static_cast<std::uint32_t>(w.y_begin);
  out.col_begin = static_cast<std::uint32_t>(w.x_begin);
  out.rows = static_cast<std::uint32_t>(w.size_y);
  out.cols = static_cast<std::uint32_t>(w.size_x);
}

inline Status fromWindow(const divnav_msg_CellWindow& w, const divnav_msg_GridInfo& g,
                         CellWindow& out) {
  if (static_cast<std::uint64_t>(w.row_begin) + w.rows > g.rows ||
      static_cast<std::uint64_t>(w.col_begin) + w.cols > g.cols) {
    return err(ErrorCode::kOutOfRange, "window outside the grid");
  }
  out = CellWindow{static_cast<int>(w.col_begin), static_cast<int>(w.row_begin),
                   static_cast<int>(w.cols), static_cast<int>(w.rows)};
  return Status::ok();
}

/// A 4x4 transform to the IDL's row-major double[16] (T_W_C fields).
inline void putTransform(const Eigen::Matrix4d& T, double (&out)[16]) noexcept {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out[r * 4 + c] = T(r, c);
  }
}

/// The 4x4 transform of an IDL row-major double[16].
inline Eigen::Matrix4d takeTransform(const double (&in)[16]) noexcept {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = in[r * 4 + c];
  }
  return T;
}

}  // namespace divnav::bridge::detail
