// SIMULATION ONLY: PNG pictures of simulated scenes and frames.
#include "divnav/sim/sim_image_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {
namespace {

cv::Scalar idColour(std::uint32_t id) {
  if (id == 0) return {0, 0, 0};
  const std::uint64_t h = splitMix64(id);
  return {static_cast<double>(60 + (h & 0xbf)), static_cast<double>(60 + ((h >> 8) & 0xbf)),
          static_cast<double>(60 + ((h >> 16) & 0xbf))};
}

cv::Scalar roomFill(RoomType t) {
  switch (t) {
    case RoomType::kHallway:
      return {225, 225, 225};
    case RoomType::kLivingRoom:
      return {200, 225, 245};
    case RoomType::kKitchen:
      return {200, 240, 210};
    case RoomType::kBathroom:
      return {245, 225, 200};
    case RoomType::kBedroom:
      return {235, 205, 235};
    case RoomType::kOffice:
      return {215, 215, 240};
  }
  return {230, 230, 230};
}

bool writePng(const std::string& path, const cv::Mat& image) {
  try {
    return cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace

Status writeTopDownPng(const Scene& scene, const std::string& path, const TopDownOptions& options) {
  if (!std::isfinite(options.pixels_per_m) || options.pixels_per_m < 5.0 ||
      options.pixels_per_m > 400.0) {
    return {ErrorCode::kInvalidArgument, "pixels_per_m must be in [5, 400]"};
  }
  const Box b = scene.bounds();
  const double margin_m = 0.5;
  const double s = options.pixels_per_m;
  const int w = static_cast<int>(std::ceil((b.size().x() + 2 * margin_m) * s));
  const int h = static_cast<int>(std::ceil((b.size().y() + 2 * margin_m) * s)) + 30;
  if (w <= 0 || h <= 0 || static_cast<double>(w) * h > 64e6) {
    return {ErrorCode::kInvalidArgument, "top-down image would be too large"};
  }
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  // World (x, y) -> pixel; y up in the picture.
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround((x - b.min_m.x() + margin_m) * s)),
                     static_cast<int>(std::lround((b.max_m.y() + margin_m - y) * s)) + 30);
  };
  const auto rect = [&](const Box& bx) {
    return cv::Rect(px(bx.min_m.x(), bx.max_m.y()), px(bx.max_m.x(), bx.min_m.y()));
  };
  for (const auto& r : scene.rooms) {
    cv::rectangle(img, cv::Rect(px(r.x_min_m, r.y_max_m), px(r.x_max_m, r.y_min_m)),
                  roomFill(r.type), cv::FILLED);
  }
  const auto drawText = [&](const std::string& text, cv::Point at, double scale, cv::Scalar c) {
    cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
  };
  for (const auto& inst : scene.instances) {
    if (inst.category == "wall") {
      for (const auto& p : inst.parts) {
        if (p.min_m.z() > 0.5) continue;  // lintels
        cv::rectangle(img, rect(p), cv::Scalar(40, 40, 40), cv::FILLED);
      }
    }
  }
  for (const auto& d : scene.doors) {
    cv::rectangle(img, rect(d.opening), cv::Scalar(60, 160, 255), cv::FILLED);
  }
  // Furniture first, then objects on top.
  for (const InstanceKind kind : {InstanceKind::kFurniture, InstanceKind::kObject}) {
    for (const auto& inst : scene.instances) {
      if (inst.kind != kind) continue;
      const cv::Scalar c =
          kind == InstanceKind::kFurniture ? cv::Scalar(120, 150, 170) : idColour(inst.id);
      const cv::Rect r = rect(inst.bounds);
      if (inst.category == "rug") {
        cv::rectangle(img, r, cv::Scalar(170, 190, 200), cv::FILLED);
        cv::rectangle(img, r, cv::Scalar(120, 140, 150), 1);
      } else {
        cv::rectangle(img, r, c, kind == InstanceKind::kFurniture ? cv::FILLED : cv::FILLED);
        cv::rectangle(img, r, cv::Scalar(30, 30, 30), 1);
      }
    }
  }
  for (const auto& inst : scene.instances) {
    const bool label = (inst.kind == InstanceKind::kFurniture && options.label_furniture) ||
                       (inst.kind == InstanceKind::kObject && options.label_objects);
    if (!label) continue;
    const cv::Rect r = rect(inst.bounds);
    const double scale = inst.kind == InstanceKind::kFurniture ? 0.38 : 0.32;
    const cv::Scalar c =
        inst.kind == InstanceKind::kFurniture ? cv::Scalar(20, 20, 20) : cv::Scalar(0, 0, 160);
    const std::string text = inst.category + " #" + std::to_string(inst.id);
    const cv::Point at = inst.kind == InstanceKind::kFurniture
                             ? cv::Point(r.x + 2, r.y + r.height / 2 + 4)
                             : cv::Point(r.x + r.width + 2, r.y + r.height);
    drawText(text, at, scale, c);
  }
  for (const auto& r : scene.rooms) {
    drawText(roomTypeName(r.type), px(r.x_min_m + 0.2, r.y_max_m - 0.35), 0.55,
             cv::Scalar(90, 60, 0));
  }
  for (const std::uint32_t id : options.highlight_ids) {
    const Instance* inst = scene.findInstance(id);
    if (inst == nullptr) continue;
    cv::Rect r = rect(inst->bounds);
    r -= cv::Point(4, 4);
    r += cv::Size(8, 8);
    cv::rectangle(img, r, cv::Scalar(255, 0, 255), 3);
  }
  for (const auto& a : options.agents) {
    const cv::Point c = px(a.x_m, a.y_m);
    const int rad = std::max(2, static_cast<int>(options.agent_radius_m * s));
    cv::circle(img, c, rad, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    const cv::Point tip = px(a.x_m + 2.5 * options.agent_radius_m * std::cos(a.yaw_rad),
                             a.y_m + 2.5 * options.agent_radius_m * std::sin(a.yaw_rad));
    cv::line(img, c, tip, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  }
  drawText("SIMULATED house, seed " + std::to_string(scene.seed) +
               " (1 m = " + std::to_string(static_cast<int>(s)) + " px)",
           cv::Point(8, 20), 0.55, cv::Scalar(0, 0, 0));
  if (!writePng(path, img)) return {ErrorCode::kIo, "cannot write \"" + path + "\""};
  return Status::ok();
}

Status writeFramePngs(const SimFrame& frame, double max_depth_m, const std::string& dir,
                      const std::string& prefix) {
  const int w = frame.width_px, h = frame.height_px;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  if (w <= 0 || h <= 0 || frame.depth_m.size() != n || frame.instance_id.size() != n ||
      frame.rgb.size() != 3 * n) {
    return {ErrorCode::kSizeMismatch, "frame buffers do not match its size"};
  }
  if (!std::isfinite(max_depth_m) || max_depth_m <= 0.0) {
    return {ErrorCode::kInvalidArgument, "max_depth_m must be finite and > 0"};
  }
  // Scale the false colour to the frame's own depth range (capped at max_depth_m).
  double far_m = 0.0;
  for (const float d : frame.depth_m) {
    if (std::isfinite(d) && d > 0.0f) far_m = std::max(far_m, static_cast<double>(d));
  }
  far_m = std::clamp(far_m, 0.5, max_depth_m);
  cv::Mat rgb(h, w, CV_8UC3);
  cv::Mat depth8(h, w, CV_8UC1);
  cv::Mat valid(h, w, CV_8UC1);
  cv::Mat labels(h, w, CV_8UC3);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      rgb.at<cv::Vec3b>(v, u) = {frame.rgb[3 * i + 2], frame.rgb[3 * i + 1], frame.rgb[3 * i]};
      const float d = frame.depth_m[i];
      const bool ok = std::isfinite(d) && d > 0.0f;
      valid.at<std::uint8_t>(v, u) = ok ? 255 : 0;
      depth8.at<std::uint8_t>(v, u) =
          static_cast<std::uint8_t>(ok ? std::clamp(255.0 * d / far_m, 0.0, 255.0) : 0.0);
      const cv::Scalar c = idColour(frame.instance_id[i]);
      labels.at<cv::Vec3b>(v, u) = {static_cast<std::uint8_t>(c[0]),
                                    static_cast<std::uint8_t>(c[1]),
                                    static_cast<std::uint8_t>(c[2])};
    }
  }
  cv::Mat depth_colour;
  cv::applyColorMap(depth8, depth_colour, cv::COLORMAP_TURBO);
  depth_colour.setTo(cv::Scalar(0, 0, 0), valid == 0);
  const auto caption = [](cv::Mat& m, const std::string& text) {
    cv::putText(m, text, cv::Point(4, 14), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255),
                1, cv::LINE_AA);
  };
  char range[64];
  std::snprintf(range, sizeof(range), "SIMULATED depth 0-%.1f m", far_m);
  caption(rgb, "SIMULATED");
  caption(depth_colour, range);
  caption(labels, "SIMULATED labels");
  const std::string base = dir + "/" + prefix;
  if (!writePng(base + "_rgb.png", rgb) || !writePng(base + "_depth.png", depth_colour) ||
      !writePng(base + "_labels.png", labels)) {
    return {ErrorCode::kIo, "cannot write frame PNGs under \"" + dir + "\""};
  }
  return Status::ok();
}

}  // namespace divnav::sim
