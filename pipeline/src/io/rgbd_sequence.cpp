#include "divnav/io/rgbd_sequence.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <system_error>

#include "divnav/core/rigid_pose.hpp"

namespace divnav::io {
namespace {

namespace fs = std::filesystem;

constexpr double kDefaultDepthScale = 1000.0;
constexpr const char* kSlambook2PoseFile = "pose.txt";
constexpr const char* kOpen3dIntrinsicsFile = "camera_primesense.json";
constexpr const char* kOpen3dTrajectoryFile = "trajectory.log";

bool isRegularFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

/// Splits a line on blanks (spaces, tabs, CR).
std::vector<std::string_view> tokenize(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

/// The whole token as a double (no trailing characters), or false.
bool parseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parseInt(std::string_view token, long* value) {
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

struct TextLine {
  int number = 0;  ///< 1-based line number in the file.
  std::vector<std::string_view> tokens;
};

/// Lines with content (not blank, not '#' comments), tokenised; `text` must outlive the result.
std::vector<TextLine> contentLines(const std::string& text) {
  std::vector<TextLine> lines;
  std::size_t pos = 0;
  int number = 0;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++number;
    const std::string_view line(text.data() + pos, eol - pos);
    auto tokens = tokenize(line);
    if (!tokens.empty() && tokens.front().front() != '#') {
      lines.push_back({number, std::move(tokens)});
    }
    pos = eol + 1;
  }
  return lines;
}

Expected<std::string> readTextFile(const fs::path& path, const std::string& what_for) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status{ErrorCode::kIo, "cannot open " + path.string() + " (" + what_for + ")"};
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Status{ErrorCode::kIo, "error while reading " + path.string()};
  return buffer.str();
}

std::string location(const fs::path& path, int line) {
  return path.filename().string() + " line " + std::to_string(line);
}

Status checkPose(const Eigen::Matrix4d& T, const fs::path& path, int line) {
  const Status s = validateRigidTransform(T);
  if (s.isOk()) return s;
  return {s.code(), location(path, line) + ": " + s.message() +
                        "; every pose must be a rigid camera-to-world transform T_W_C"};
}

/// pose.txt: one `tx ty tz qx qy qz qw` line per frame.
Expected<std::vector<Eigen::Matrix4d>> parseSlambook2Poses(const std::string& text,
                                                           const fs::path& path) {
  std::vector<Eigen::Matrix4d> poses;
  for (const TextLine& line : contentLines(text)) {
    if (line.tokens.size() != 7) {
      return Status{ErrorCode::kParse, location(path, line.number) + " has " +
                                           std::to_string(line.tokens.size()) +
                                           " fields; expected 7: 'tx ty tz qx qy qz qw'"};
    }
    double v[7];
    for (int k = 0; k < 7; ++k) {
      if (!parseDouble(line.tokens[k], &v[k])) {
        return Status{ErrorCode::kParse, location(path, line.number) + ": field " +
                                             std::to_string(k + 1) + " '" +
                                             std::string(line.tokens[k]) +
                                             "' is not a number; expected 'tx ty tz qx qy qz qw'"};
      }
    }
    auto T = transformFromTranslationQuaternion(v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
    if (!T) {
      return Status{T.status().code(), location(path, line.number) + ": " + T.status().message() +
                                           "; the line order is 'tx ty tz qx qy qz qw'"};
    }
    if (Status s = checkPose(*T, path, line.number); !s) return s;
    poses.push_back(*T);
  }
  return poses;
}

/// Open3D .log: per frame a metadata line `i j k`, then the 4x4 matrix row by row.
Expected<std::vector<Eigen::Matrix4d>> parseOpen3dTrajectory(const std::string& text,
                                                             const fs::path& path) {
  const std::vector<TextLine> lines = contentLines(text);
  if (lines.size() % 5 != 0) {
    return Status{ErrorCode::kParse,
                  path.filename().string() + " has " + std::to_string(lines.size()) +
                      " non-blank lines, not a multiple of 5; each frame needs a line 'i j k' "
                      "and four matrix rows (is a line missing?)"};
  }
  std::vector<Eigen::Matrix4d> poses;
  for (std::size_t f = 0; f < lines.size() / 5; ++f) {
    const TextLine& header = lines[5 * f];
    long ids[3];
    if (header.tokens.size() != 3 || !parseInt(header.tokens[0], &ids[0]) ||
        !parseInt(header.tokens[1], &ids[1]) || !parseInt(header.tokens[2], &ids[2])) {
      return Status{ErrorCode::kParse, location(path, header.number) +
                                           ": expected the frame header 'i j k' (three integers)"};
    }
    if (ids[0] != static_cast<long>(f)) {
      return Status{ErrorCode::kParse, location(path, header.number) + ": frame header says " +
                                           std::to_string(ids[0]) + " but this is entry " +
                                           std::to_string(f) +
                                           "; entries must list frames 0, 1, 2, ... in order"};
    }
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r) {
      const TextLine& row = lines[5 * f + 1 + r];
      if (row.tokens.size() != 4) {
        return Status{ErrorCode::kParse, location(path, row.number) + " has " +
                                             std::to_string(row.tokens.size()) +
                                             " fields; expected a matrix row of 4 numbers"};
      }
      for (int c = 0; c < 4; ++c) {
        if (!parseDouble(row.tokens[c], &T(r, c))) {
          return Status{ErrorCode::kParse, location(path, row.number) + ": '" +
                                               std::string(row.tokens[c]) +
                                               "' is not a number (matrix row expected)"};
        }
      }
    }
    if (Status s = checkPose(T, path, header.number); !s) return s;
    poses.push_back(T);
  }
  return poses;
}

Expected<double> jsonNumber(const nlohmann::json& j, const char* key, const fs::path& path) {
  if (!j.contains(key) || !j[key].is_number()) {
    return Status{ErrorCode::kParse,
                  path.string() + ": missing or non-numeric \"" + std::string(key) + "\""};
  }
  return j[key].get<double>();
}

Expected<int> jsonInt(const nlohmann::json& j, const char* key, const fs::path& path) {
  if (!j.contains(key) || !j[key].is_number_integer()) {
    return Status{ErrorCode::kParse, path.string() + ": missing or non-integer \"" +
                                         std::string(key) + "\" (image size in pixels)"};
  }
  return j[key].get<int>();
}

std::string formatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

/// cv::imread that never throws (a decoder error on a corrupt file gives an empty image).
cv::Mat readImageNoThrow(const fs::path& path) {
  try {
    return cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return {};
  }
}

/// Loads a 16-bit single-channel depth image and converts it to metres.
Status loadDepth(const fs::path& path, double depth_scale, cv::Mat* raw) {
  *raw = readImageNoThrow(path);
  if (raw->empty()) {
    return {ErrorCode::kIo, "cannot read depth image " + path.string() +
                                " (missing or not an image OpenCV can decode)"};
  }
  if (raw->type() != CV_16UC1) {
    const int bits = static_cast<int>(8 * raw->elemSize1());
    return {ErrorCode::kParse, path.filename().string() + " is " + std::to_string(bits) +
                                   "-bit with " + std::to_string(raw->channels()) +
                                   " channel(s); depth must be 16-bit single channel in raw "
                                   "units of 1/" +
                                   formatNumber(depth_scale) +
                                   " m (8-bit depth has lost its precision: re-export it)"};
  }
  return Status::ok();
}

/// Loads an 8-bit colour image (BGR, BGRA or grey) as RGB.
Status loadColor(const fs::path& path, cv::Mat* rgb) {
  const cv::Mat raw = readImageNoThrow(path);
  if (raw.empty()) {
    return {ErrorCode::kIo, "cannot read colour image " + path.string() +
                                " (missing or not an image OpenCV can decode)"};
  }
  switch (raw.type()) {
    case CV_8UC3:
      cv::cvtColor(raw, *rgb, cv::COLOR_BGR2RGB);
      return Status::ok();
    case CV_8UC4:
      cv::cvtColor(raw, *rgb, cv::COLOR_BGRA2RGB);
      return Status::ok();
    case CV_8UC1:
      cv::cvtColor(raw, *rgb, cv::COLOR_GRAY2RGB);
      return Status::ok();
    default:
      return {ErrorCode::kParse, path.filename().string() +
                                     " is not an 8-bit grey, colour or colour+alpha image; "
                                     "convert it to 8-bit RGB"};
  }
}

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

const char* rgbdFormatName(RgbdFormat format) noexcept {
  switch (format) {
    case RgbdFormat::kSlambook2:
      return "slambook2";
    case RgbdFormat::kOpen3d:
      return "open3d";
  }
  return "unknown";
}

Expected<RgbdFormat> parseRgbdFormat(std::string_view name) {
  if (name == "slambook2") return RgbdFormat::kSlambook2;
  if (name == "open3d") return RgbdFormat::kOpen3d;
  return Status{ErrorCode::kInvalidArgument,
                "unknown RGB-D format '" + std::string(name) + "'; use slambook2 or open3d"};
}

CameraIntrinsics slambook2DefaultIntrinsics() {
  CameraIntrinsics k;
  k.fx_px = 518.0;
  k.fy_px = 519.0;
  k.cx_px = 325.5;
  k.cy_px = 253.5;
  k.width_px = 640;
  k.height_px = 480;
  return k;
}

Expected<CameraIntrinsics> readCameraIntrinsicsJson(const std::filesystem::path& path) {
  auto text = readTextFile(path, "camera intrinsics JSON");
  if (!text) return text.status();
  return parseCameraIntrinsicsJson(*text, path);
}

Expected<std::vector<Eigen::Matrix4d>> parseRgbdPoses(RgbdFormat format, const std::string& text,
                                                      const std::filesystem::path& path) {
  return format == RgbdFormat::kSlambook2 ? parseSlambook2Poses(text, path)
                                          : parseOpen3dTrajectory(text, path);
}

Expected<CameraIntrinsics> parseCameraIntrinsicsJson(std::string_view text,
                                                     const std::filesystem::path& path) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return Status{ErrorCode::kParse, path.string() + " is not a JSON object"};
  }
  CameraIntrinsics k;
  auto width = jsonInt(j, "width", path);
  if (!width) return width.status();
  auto height = jsonInt(j, "height", path);
  if (!height) return height.status();
  k.width_px = *width;
  k.height_px = *height;
  if (j.contains("intrinsic_matrix")) {
    const nlohmann::json& m = j["intrinsic_matrix"];
    if (!m.is_array() || m.size() != 9) {
      return Status{ErrorCode::kParse,
                    path.string() + ": \"intrinsic_matrix\" must be an array of 9 numbers"};
    }
    double v[9];
    for (int i = 0; i < 9; ++i) {
      if (!m[i].is_number()) {
        return Status{ErrorCode::kParse, path.string() + ": \"intrinsic_matrix\" entry " +
                                             std::to_string(i) + " is not a number"};
      }
      v[i] = m[i].get<double>();
    }
    // Column-major: K(r, c) = v[c * 3 + r].
    if (v[1] != 0.0 || v[2] != 0.0 || v[5] != 0.0 || v[8] != 1.0) {
      return Status{ErrorCode::kInvalidArgument,
                    path.string() +
                        ": \"intrinsic_matrix\" is not [fx,0,0, 0,fy,0, cx,cy,1]; Open3D stores "
                        "the 3x3 matrix column-major (a row-major matrix puts cx at entry 2)"};
    }
    if (v[3] != 0.0) {
      return Status{ErrorCode::kInvalidArgument,
                    path.string() + ": a skewed intrinsic matrix (entry 3 != 0) is not supported"};
    }
    k.fx_px = v[0];
    k.fy_px = v[4];
    k.cx_px = v[6];
    k.cy_px = v[7];
  } else {
    const char* keys[4] = {"fx", "fy", "cx", "cy"};
    double* fields[4] = {&k.fx_px, &k.fy_px, &k.cx_px, &k.cy_px};
    for (int i = 0; i < 4; ++i) {
      auto value = jsonNumber(j, keys[i], path);
      if (!value) {
        return Status{ErrorCode::kParse,
                      value.status().message() +
                          "; give either \"intrinsic_matrix\" (Open3D) or fx, fy, cx, cy"};
      }
      *fields[i] = *value;
    }
  }
  if (Status s = k.validate(); !s) {
    return Status{s.code(), path.string() + ": " + s.message()};
  }
  return k;
}

Expected<RgbdSequence> RgbdSequence::open(RgbdFormat format, const std::filesystem::path& dir,
                                          const RgbdSequenceOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return Status{ErrorCode::kIo, "RGB-D folder " + dir.string() + " does not exist"};
  }
  if (!std::isfinite(options.depth_scale) || options.depth_scale < 0.0) {
    return Status{ErrorCode::kInvalidArgument,
                  "depth_scale must be positive raw units per metre (or 0 for the default)"};
  }
  RgbdSequence seq;
  seq.format_ = format;
  seq.dir_ = dir;
  seq.depth_scale_ = options.depth_scale > 0.0 ? options.depth_scale : kDefaultDepthScale;

  // Image files: consecutive numbers from the format's first index, both images required.
  const int first = format == RgbdFormat::kSlambook2 ? 1 : 0;
  char name[64];
  for (int n = first;; ++n) {
    std::string color;
    std::string depth;
    if (format == RgbdFormat::kSlambook2) {
      std::snprintf(name, sizeof(name), "color_%d.png", n);
      color = name;
      std::snprintf(name, sizeof(name), "depth_%d.pgm", n);
      depth = name;
    } else {
      std::snprintf(name, sizeof(name), "color_%05d.jpg", n);
      color = name;
      if (!isRegularFile(dir / color)) {
        std::snprintf(name, sizeof(name), "color_%05d.png", n);
        if (isRegularFile(dir / name)) color = name;
      }
      std::snprintf(name, sizeof(name), "depth_%05d.png", n);
      depth = name;
    }
    const bool has_color = isRegularFile(dir / color);
    const bool has_depth = isRegularFile(dir / depth);
    if (!has_color && !has_depth) break;
    if (has_color != has_depth) {
      return Status{ErrorCode::kIo, (dir / (has_color ? depth : color)).string() +
                                        " is missing; every frame needs both " + color + " and " +
                                        depth};
    }
    seq.file_numbers_.push_back(n);
    seq.color_names_.push_back(color);
    seq.depth_names_.push_back(depth);
  }
  if (seq.file_numbers_.empty()) {
    const std::string expected = format == RgbdFormat::kSlambook2
                                     ? "color_1.png + depth_1.pgm, color_2.png + ..."
                                     : "color_00000.jpg + depth_00000.png, color_00001.jpg + ...";
    return Status{ErrorCode::kIo, "no frames in " + dir.string() + ": a " + rgbdFormatName(format) +
                                      " folder holds " + expected};
  }

  // Poses.
  const fs::path pose_path =
      dir / (format == RgbdFormat::kSlambook2 ? kSlambook2PoseFile : kOpen3dTrajectoryFile);
  auto pose_text = readTextFile(pose_path, format == RgbdFormat::kSlambook2
                                               ? "slambook2 poses, one 'tx ty tz qx qy qz qw' line "
                                                 "per frame"
                                               : "Open3D trajectory: per frame 'i j k' then a 4x4 "
                                                 "matrix");
  if (!pose_text) return pose_text.status();
  auto poses = parseRgbdPoses(format, *pose_text, pose_path);
  if (!poses) return poses.status();
  if (poses->size() != seq.file_numbers_.size()) {
    return Status{ErrorCode::kSizeMismatch,
                  pose_path.string() + " has " + std::to_string(poses->size()) +
                      " poses but the folder has " + std::to_string(seq.file_numbers_.size()) +
                      " frames; give exactly one pose per frame, in frame order"};
  }
  seq.poses_W_C_ = std::move(*poses);

  // Intrinsics.
  if (!options.intrinsics_override_path.empty()) {
    auto k = readCameraIntrinsicsJson(options.intrinsics_override_path);
    if (!k) return k.status();
    seq.intrinsics_ = *k;
  } else if (format == RgbdFormat::kSlambook2) {
    seq.intrinsics_ = slambook2DefaultIntrinsics();
  } else {
    auto k = readCameraIntrinsicsJson(dir / kOpen3dIntrinsicsFile);
    if (!k) return k.status();
    seq.intrinsics_ = *k;
  }
  return seq;
}

std::filesystem::path RgbdSequence::colorPath(std::size_t i) const {
  return dir_ / color_names_[i];
}

std::filesystem::path RgbdSequence::depthPath(std::size_t i) const {
  return dir_ / depth_names_[i];
}

Expected<RgbdFrameData> RgbdSequence::frame(std::size_t i) const {
  RgbdFrameData out;
  if (Status s = readFrame(i, &out); !s) return s;
  return out;
}

Status RgbdSequence::readFrame(std::size_t i, RgbdFrameData* out) const {
  if (out == nullptr) return {ErrorCode::kInvalidArgument, "readFrame: out is null"};
  if (i >= size()) {
    return {ErrorCode::kOutOfRange, "frame " + std::to_string(i) +
                                        " requested but the sequence has " +
                                        std::to_string(size()) + " frames"};
  }
  cv::Mat depth_raw;
  if (Status s = loadDepth(depthPath(i), depth_scale_, &depth_raw); !s) return s;
  cv::Mat rgb;
  if (Status s = loadColor(colorPath(i), &rgb); !s) return s;
  if (depth_raw.cols != rgb.cols || depth_raw.rows != rgb.rows) {
    return {ErrorCode::kSizeMismatch, depth_names_[i] + " is " +
                                          sizeText(depth_raw.cols, depth_raw.rows) + " but " +
                                          color_names_[i] + " is " + sizeText(rgb.cols, rgb.rows) +
                                          "; depth must be registered to the colour image"};
  }
  if (depth_raw.cols != intrinsics_.width_px || depth_raw.rows != intrinsics_.height_px) {
    return {ErrorCode::kSizeMismatch, depth_names_[i] + " is " +
                                          sizeText(depth_raw.cols, depth_raw.rows) +
                                          " but the intrinsics are for " +
                                          sizeText(intrinsics_.width_px, intrinsics_.height_px) +
                                          "; give an intrinsics file for this image size"};
  }
  const int w = depth_raw.cols;
  const int h = depth_raw.rows;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  out->index = i;
  out->file_number = file_numbers_[i];
  out->width_px = w;
  out->height_px = h;
  out->intrinsics = intrinsics_;
  out->T_W_C = poses_W_C_[i];
  out->depth_m.resize(n);
  out->rgb.resize(3 * n);
  for (int v = 0; v < h; ++v) {
    const std::uint16_t* src = depth_raw.ptr<std::uint16_t>(v);
    float* dst = out->depth_m.data() + static_cast<std::size_t>(v) * w;
    // Division (not a multiplication by 1/scale) so that a value is exactly raw / scale rounded
    // once.
    for (int u = 0; u < w; ++u) dst[u] = static_cast<float>(src[u] / depth_scale_);
    const std::uint8_t* rgb_row = rgb.ptr<std::uint8_t>(v);
    std::copy(rgb_row, rgb_row + 3 * w, out->rgb.data() + 3 * static_cast<std::size_t>(v) * w);
  }
  return Status::ok();
}

}  // namespace divnav::io
