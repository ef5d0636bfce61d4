#pragma once
/// @file io_test_support.hpp
/// Helpers for the io tests: a scratch folder per test, file editing, a synthetic plane scene.

#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/Core>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"

namespace divnav::io::test_support {

inline std::filesystem::path rgbdDataDir() {
  return std::filesystem::path(DIVNAV_SHARED_DIR) / "data" / "rgbd";
}
inline std::filesystem::path slambook2Dir() { return rgbdDataDir() / "slambook2_dining"; }
inline std::filesystem::path open3dDir() { return rgbdDataDir() / "iclnuim_livingroom"; }

/// A fresh, empty folder under the system temp dir, removed when the object dies.
class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "divnav_io_" + std::to_string(::getpid()) + "_" +
                       std::to_string(counter.fetch_add(1)) + "_" +
                       (info != nullptr ? std::string(info->name()) : std::string("x"));
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

  /// Copies every file of `source` into this folder; returns the folder.
  const std::filesystem::path& copyFrom(const std::filesystem::path& source) const {
    for (const auto& entry : std::filesystem::directory_iterator(source)) {
      std::filesystem::copy_file(entry.path(), path_ / entry.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
    }
    return path_;
  }

 private:
  std::filesystem::path path_;
};

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

/// Lines of a text file (without the newline).
inline std::vector<std::string> readLines(const std::filesystem::path& p) {
  std::vector<std::string> lines;
  std::istringstream in(readText(p));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline void writeLines(const std::filesystem::path& p, const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  writeText(p, text);
}

/// Depth image (z along the optical axis, metres, 0 = no hit) of the plane n_W . p = d_W seen by
/// a pinhole camera at T_W_C; only intersections in front of the camera within max_depth_m.
inline std::vector<float> renderPlaneDepth(const CameraIntrinsics& k, const Eigen::Matrix4d& T_W_C,
                                           const Eigen::Vector3d& n_W, double d_W,
                                           double max_depth_m = 20.0) {
  std::vector<float> depth(static_cast<std::size_t>(k.width_px) * k.height_px, 0.0f);
  const Eigen::Matrix3d R = T_W_C.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_W_C.block<3, 1>(0, 3);
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      // Ray with z_C = 1: p_C = s * r, depth = s.
      const Eigen::Vector3d r((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
      const double denom = n_W.dot(R * r);
      if (std::abs(denom) < 1e-12) continue;
      const double s = (d_W - n_W.dot(t)) / denom;
      if (s > 0.0 && s < max_depth_m) {
        depth[static_cast<std::size_t>(v) * k.width_px + u] = static_cast<float>(s);
      }
    }
  }
  return depth;
}

}  // namespace divnav::io::test_support
