#include "divnav/robot_io/frame_sync.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "divnav/core/rigid_pose.hpp"

namespace divnav::robot_io {

namespace {

constexpr std::uint32_t kMaxSide = 8192;

void say(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
}

int colorBytes(std::string_view e) {
  if (e == "rgb8" || e == "bgr8") return 3;
  if (e == "rgba8" || e == "bgra8") return 4;
  return 0;
}

int depthBytes(std::string_view e) {
  if (e == "16UC1" || e == "mono16") return 2;
  if (e == "32FC1") return 4;
  return 0;
}

/// Width, height, step and size agree for `bpp` bytes per pixel.
bool fits(const ImageView& im, int bpp, std::string* why) {
  if (im.width == 0 || im.height == 0 || im.width > kMaxSide || im.height > kMaxSide) {
    say(why, "image size " + std::to_string(im.width) + "x" + std::to_string(im.height));
    return false;
  }
  const std::uint64_t row = static_cast<std::uint64_t>(im.width) * static_cast<std::uint64_t>(bpp);
  if (im.step < row || im.data == nullptr ||
      im.size < static_cast<std::uint64_t>(im.step) * (im.height - 1) + row) {
    say(why, "step " + std::to_string(im.step) + " / " + std::to_string(im.size) +
                 " bytes do not hold " + std::to_string(im.width) + "x" +
                 std::to_string(im.height) + " pixels of " + std::to_string(bpp) + " bytes");
    return false;
  }
  return true;
}

}  // namespace

FrameSync::FrameSync(FrameSyncConfig config) : config_(std::move(config)) {
  poses_.reserve(std::max<std::size_t>(2, config_.pose_buffer));
}

bool FrameSync::addColor(const ImageView& im, std::string* why) {
  const int bpp = colorBytes(im.encoding);
  if (bpp == 0) {
    ++counters_.unsupported_encoding;
    say(why, "colour encoding '" + std::string(im.encoding) + "' (rgb8, bgr8, rgba8, bgra8)");
    return false;
  }
  if (!fits(im, bpp, why)) {
    ++counters_.bad_image;
    return false;
  }
  if (ready_) {  // a frame nobody took
    ++counters_.not_taken;
    ready_ = false;
    color_.valid = depth_.valid = false;
  }
  if (pending_) {  // the frame that waited for its pose loses its colour image
    ++counters_.pose_missing;
    pending_ = false;
    color_.valid = depth_.valid = false;
  }
  if (color_.valid) ++counters_.unpaired;
  color_.valid = true;
  color_.stamp_ns = im.stamp_ns;
  color_.width = im.width;
  color_.height = im.height;
  color_.rgb.resize(static_cast<std::size_t>(im.width) * im.height * 3);
  const bool bgr = im.encoding[0] == 'b';
  for (std::uint32_t v = 0; v < im.height; ++v) {
    const std::uint8_t* src = im.data + static_cast<std::size_t>(v) * im.step;
    std::uint8_t* dst = color_.rgb.data() + static_cast<std::size_t>(v) * im.width * 3;
    for (std::uint32_t u = 0; u < im.width; ++u, src += bpp, dst += 3) {
      dst[0] = bgr ? src[2] : src[0];
      dst[1] = src[1];
      dst[2] = bgr ? src[0] : src[2];
    }
  }
  return tryPair(why);
}

bool FrameSync::addDepth(const ImageView& im, std::string* why) {
  const int bpp = depthBytes(im.encoding);
  if (bpp == 0) {
    ++counters_.unsupported_encoding;
    say(why, "depth encoding '" + std::string(im.encoding) + "' (16UC1, mono16, 32FC1)");
    return false;
  }
  if (!fits(im, bpp, why)) {
    ++counters_.bad_image;
    return false;
  }
  if (ready_) {
    ++counters_.not_taken;
    ready_ = false;
    color_.valid = depth_.valid = false;
  }
  if (pending_) {
    ++counters_.pose_missing;
    pending_ = false;
    color_.valid = depth_.valid = false;
  }
  if (depth_.valid) ++counters_.unpaired;
  depth_.valid = true;
  depth_.stamp_ns = im.stamp_ns;
  depth_.width = im.width;
  depth_.height = im.height;
  depth_.depth_m.resize(static_cast<std::size_t>(im.width) * im.height);
  for (std::uint32_t v = 0; v < im.height; ++v) {
    const std::uint8_t* src = im.data + static_cast<std::size_t>(v) * im.step;
    float* dst = depth_.depth_m.data() + static_cast<std::size_t>(v) * im.width;
    for (std::uint32_t u = 0; u < im.width; ++u, src += bpp) {
      float d = 0.0f;
      if (bpp == 2) {
        const std::uint16_t mm = im.big_endian ? static_cast<std::uint16_t>(src[0] << 8 | src[1])
                                               : static_cast<std::uint16_t>(src[1] << 8 | src[0]);
        d = static_cast<float>(mm) * 0.001f;
      } else {
        std::uint8_t b[4] = {src[0], src[1], src[2], src[3]};
        if (im.big_endian) {
          std::swap(b[0], b[3]);
          std::swap(b[1], b[2]);
        }
        std::memcpy(&d, b, 4);
        if (!std::isfinite(d) || d < 0.0f) d = 0.0f;
      }
      dst[u] = d;
    }
  }
  return tryPair(why);
}

bool FrameSync::addCameraInfo(const CameraInfoView& info, std::string* why) {
  CameraIntrinsics k;
  k.fx_px = info.k[0];
  k.fy_px = info.k[4];
  k.cx_px = info.k[2];
  k.cy_px = info.k[5];
  k.width_px = static_cast<int>(std::min<std::uint32_t>(info.width, kMaxSide + 1));
  k.height_px = static_cast<int>(std::min<std::uint32_t>(info.height, kMaxSide + 1));
  Status s = k.validate();
  if (s && (info.width > kMaxSide || info.height > kMaxSide)) {
    s = Status(ErrorCode::kInvalidArgument, "camera info size over 8192");
  }
  if (!s) {
    ++counters_.bad_camera_info;
    say(why, s.message());
    return false;
  }
  info_ = info;
  return ready_;
}

bool FrameSync::addPose(std::int64_t stamp_ns, const Eigen::Matrix4d& T, std::string* why) {
  if (Status s = validateRigidTransform(T); !s) {
    ++counters_.bad_pose;
    say(why, "the pose is not a finite rigid transform: " + s.message());
    return false;
  }
  if (!poses_.empty() && stamp_ns <= poses_.back().stamp_ns) {
    ++counters_.bad_pose;
    say(why, "pose stamp " + std::to_string(stamp_ns) + " not after the previous one");
    return false;
  }
  if (poses_.size() >= std::max<std::size_t>(2, config_.pose_buffer)) poses_.erase(poses_.begin());
  Pose p;
  p.stamp_ns = stamp_ns;
  p.t = T.topRightCorner<3, 1>();
  p.q = Eigen::Quaterniond(Eigen::Matrix3d(T.topLeftCorner<3, 3>())).normalized();
  poses_.push_back(p);
  if (pending_) {
    Eigen::Matrix4d T_W_B;
    const int r = poseAt(color_.stamp_ns, T_W_B, why);
    if (r != 0) {
      pending_ = false;
      if (r > 0) {
        ready_ = true;
        ready_stamp_ = color_.stamp_ns;
        ready_T_W_C_ = T_W_B * config_.T_B_C;
      } else {
        color_.valid = depth_.valid = false;
      }
    }
  }
  return ready_;
}

int FrameSync::poseAt(std::int64_t t, Eigen::Matrix4d& out, std::string* why) {
  if (poses_.empty()) return 0;
  if (t < poses_.front().stamp_ns) {
    ++counters_.pose_too_old;
    say(why, "the frame is older than every buffered pose");
    return -1;
  }
  auto setFrom = [&](const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    out.setIdentity();
    out.topLeftCorner<3, 3>() = q.toRotationMatrix();
    out.topRightCorner<3, 1>() = p;
  };
  const Pose& newest = poses_.back();
  if (t >= newest.stamp_ns) {
    if (t - newest.stamp_ns > config_.max_pose_dt_ns) return 0;  // wait for a newer pose
    setFrom(newest.t, newest.q);
    return 1;
  }
  // poses_[i].stamp <= t < poses_[i + 1].stamp
  auto after = std::upper_bound(poses_.begin(), poses_.end(), t,
                                [](std::int64_t x, const Pose& p) { return x < p.stamp_ns; });
  const Pose& p1 = *after;
  const Pose& p0 = *(after - 1);
  if (std::min(t - p0.stamp_ns, p1.stamp_ns - t) > config_.max_pose_dt_ns) {
    ++counters_.pose_too_far;
    say(why, "no pose within the bound of the frame's stamp");
    return -1;
  }
  const double a =
      static_cast<double>(t - p0.stamp_ns) / static_cast<double>(p1.stamp_ns - p0.stamp_ns);
  setFrom(p0.t + a * (p1.t - p0.t), p0.q.slerp(a, p1.q));
  return 1;
}

bool FrameSync::tryPair(std::string* why) {
  if (!color_.valid || !depth_.valid || ready_) return ready_;
  const std::int64_t dt = color_.stamp_ns - depth_.stamp_ns;
  if (dt > config_.max_pair_dt_ns || -dt > config_.max_pair_dt_ns) return false;  // wait
  auto drop = [&](std::uint64_t& counter, const std::string& text) {
    ++counter;
    say(why, text);
    color_.valid = depth_.valid = false;
    return false;
  };
  if (color_.width != depth_.width || color_.height != depth_.height) {
    return drop(counters_.size_mismatch,
                "colour " + std::to_string(color_.width) + "x" + std::to_string(color_.height) +
                    " and depth " + std::to_string(depth_.width) + "x" +
                    std::to_string(depth_.height) + " (register depth to colour)");
  }
  if (!info_) return drop(counters_.no_camera_info, "no camera info yet");
  if (info_->width != color_.width || info_->height != color_.height) {
    return drop(counters_.size_mismatch, "camera info " + std::to_string(info_->width) + "x" +
                                             std::to_string(info_->height) +
                                             " is not the images' size");
  }
  Eigen::Matrix4d T_W_B;
  const int r = poseAt(color_.stamp_ns, T_W_B, why);
  if (r == 0) {
    pending_ = true;
    return false;
  }
  if (r < 0) {
    color_.valid = depth_.valid = false;
    return false;
  }
  ready_ = true;
  ready_stamp_ = color_.stamp_ns;
  ready_T_W_C_ = T_W_B * config_.T_B_C;
  return true;
}

std::optional<std::int64_t> FrameSync::take(dataflow::ObservationMsg& out) {
  if (!ready_) return std::nullopt;
  ready_ = false;
  out.width_px = static_cast<int>(color_.width);
  out.height_px = static_cast<int>(color_.height);
  out.rgb.assign(color_.rgb.begin(), color_.rgb.end());
  out.depth_m.assign(depth_.depth_m.begin(), depth_.depth_m.end());
  out.labels.clear();
  out.intrinsics.fx_px = info_->k[0];
  out.intrinsics.fy_px = info_->k[4];
  out.intrinsics.cx_px = info_->k[2];
  out.intrinsics.cy_px = info_->k[5];
  out.intrinsics.width_px = static_cast<int>(info_->width);
  out.intrinsics.height_px = static_cast<int>(info_->height);
  out.T_W_C = ready_T_W_C_;
  color_.valid = depth_.valid = false;
  ++counters_.frames;
  return ready_stamp_;
}

}  // namespace divnav::robot_io
