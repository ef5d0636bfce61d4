#pragma once
/// @file rgbd_sequence.hpp
/// Readers for recorded RGB-D sequences on disk (the folders in shared/data/rgbd).
///
/// Formats:
/// - kSlambook2: `color_N.png` (8-bit colour), `depth_N.pgm` (16-bit, millimetres), N = 1, 2, ...;
///   `pose.txt` with one line `tx ty tz qx qy qz qw` (T_W_C) per frame, in frame order. The
///   intrinsics are not stored in the folder; the defaults are those of the slambook2 code
///   (fx 518.0, fy 519.0, cx 325.5, cy 253.5, 640x480, scale 1000), or an override file.
/// - kOpen3d: `color_0000N.jpg` (or .png), `depth_0000N.png` (16-bit, millimetres), N = 0, 1, ...;
///   `camera_primesense.json` (Open3D PinholeCameraIntrinsic: width, height, intrinsic_matrix as a
///   column-major 3x3) and `trajectory.log` (per frame a line `i j k` whose first number is the
///   frame index, then four lines of the 4x4 camera-to-world matrix T_W_C).
///
/// Blank lines and lines starting with '#' are ignored in the pose files.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "divnav/core/camera_intrinsics.hpp"
#include "divnav/core/status.hpp"
#include "divnav/io/rgbd_frame.hpp"

namespace divnav::io {

enum class RgbdFormat { kSlambook2, kOpen3d };

/// "slambook2" or "open3d" (the names the command line uses).
const char* rgbdFormatName(RgbdFormat format) noexcept;
/// The format for a name from rgbdFormatName; kInvalidArgument listing the valid names otherwise.
Expected<RgbdFormat> parseRgbdFormat(std::string_view name);

/// The intrinsics the slambook2 ch5 code uses for its dining-room frames.
CameraIntrinsics slambook2DefaultIntrinsics();

/// Reads camera intrinsics from JSON. Two forms are accepted:
/// - Open3D PinholeCameraIntrinsic: {"width", "height", "intrinsic_matrix": [9 numbers,
/// column-major,
///   i.e. fx, 0, 0, 0, fy, 0, cx, cy, 1]};
/// - explicit: {"width", "height", "fx", "fy", "cx", "cy"}.
/// Errors (kIo, kParse, kInvalidArgument) name the file and what to change. Thread safe.
Expected<CameraIntrinsics> readCameraIntrinsicsJson(const std::filesystem::path& path);
/// readCameraIntrinsicsJson() of a file's text; `path` only names the file in errors.
Expected<CameraIntrinsics> parseCameraIntrinsicsJson(std::string_view text,
                                                     const std::filesystem::path& path);

/// The poses of a format's pose file (slambook2 pose.txt or Open3D trajectory.log) from the file's
/// text, validated as RgbdSequence::open() does; `path` only names the file in errors (kParse
/// with the line number, kBadPose / kNonFinite). Thread safe.
Expected<std::vector<Eigen::Matrix4d>> parseRgbdPoses(RgbdFormat format, const std::string& text,
                                                      const std::filesystem::path& path);

struct RgbdSequenceOptions {
  /// Optional JSON file (see readCameraIntrinsicsJson) replacing the format's intrinsics.
  std::filesystem::path intrinsics_override_path;
  /// Raw depth units per metre; 0 = the format's default (1000 for both formats: millimetres).
  double depth_scale = 0.0;
};

/// A recorded sequence: the file list, poses and intrinsics are read by open(); images are decoded
/// on demand by frame() / readFrame(). Immutable after open(): every const method is thread safe.
/// The files are not locked; a folder changed after open() gives errors from frame(), not crashes.
class RgbdSequence {
 public:
  /// Scans `dir`, parses and validates every pose (validateRigidTransform) and the intrinsics.
  /// Fails with kIo (missing folder or file), kParse (unparsable line, with file and line number),
  /// kSizeMismatch (pose count differs from the image count), kBadPose / kNonFinite (a pose that
  /// is not rigid) or kInvalidArgument (bad intrinsics or options). Thread safe.
  static Expected<RgbdSequence> open(RgbdFormat format, const std::filesystem::path& dir,
                                     const RgbdSequenceOptions& options = {});

  RgbdFormat format() const noexcept { return format_; }
  const std::filesystem::path& directory() const noexcept { return dir_; }
  /// Number of frames (each has a colour image, a depth image and a pose).
  std::size_t size() const noexcept { return poses_W_C_.size(); }
  const CameraIntrinsics& intrinsics() const noexcept { return intrinsics_; }
  double depthScale() const noexcept { return depth_scale_; }
  /// T_W_C of frame i (i < size(); not checked).
  const Eigen::Matrix4d& pose(std::size_t i) const noexcept { return poses_W_C_[i]; }
  std::filesystem::path colorPath(std::size_t i) const;
  std::filesystem::path depthPath(std::size_t i) const;

  /// Decodes frame i. Fails with kOutOfRange (i >= size()), kIo (unreadable image), kParse (depth
  /// not 16-bit single channel, colour not 8-bit), kSizeMismatch (depth and colour sizes differ,
  /// or differ from the intrinsics). Thread safe (const, touches only the files).
  Expected<RgbdFrameData> frame(std::size_t i) const;

  /// As frame(), into caller storage: `out`'s vectors are resized, so reusing the same object
  /// for frames of one size does not reallocate them (the image decoder itself still allocates).
  /// On error `out` is left unchanged. Thread safe for distinct `out` objects.
  Status readFrame(std::size_t i, RgbdFrameData* out) const;

 private:
  RgbdSequence() = default;

  RgbdFormat format_ = RgbdFormat::kSlambook2;
  std::filesystem::path dir_;
  CameraIntrinsics intrinsics_;
  double depth_scale_ = 1000.0;
  std::vector<int> file_numbers_;
  std::vector<std::string> color_names_;
  std::vector<std::string> depth_names_;
  std::vector<Eigen::Matrix4d> poses_W_C_;
};

}  // namespace divnav::io
