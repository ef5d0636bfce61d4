#include "divnav/io/map_layer_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace divnav::io {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxPixelsPerCell = 64;
constexpr int kColourBarPanelWidthPx = 100;
constexpr int kColourBarMinHeightPx = 120;

Status checkGridArgs(const void* data, int size_x, int size_y, const char* what) {
  if (data == nullptr) return {ErrorCode::kInvalidArgument, std::string(what) + " is null"};
  if (size_x <= 0 || size_y <= 0) {
    return {ErrorCode::kInvalidArgument, std::string(what) + ": grid size must be positive (" +
                                             std::to_string(size_x) + "x" + std::to_string(size_y) +
                                             ")"};
  }
  return Status::ok();
}

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Status checkOutputPath(const fs::path& path, std::initializer_list<const char*> extensions) {
  if (path.empty()) return {ErrorCode::kInvalidArgument, "output path is empty"};
  const std::string ext = lowerExtension(path);
  bool known = false;
  std::string list;
  for (const char* e : extensions) {
    known = known || ext == e;
    list += std::string(list.empty() ? "" : " or ") + e;
  }
  if (!known) {
    return {ErrorCode::kInvalidArgument,
            path.string() + ": the file name must end in " + list + " (it selects the format)"};
  }
  const fs::path parent = path.parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return {ErrorCode::kIo, "cannot write " + path.string() + ": folder " + parent.string() +
                                " does not exist (create it first)"};
  }
  return Status::ok();
}

Status writeImage(const fs::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    return {ErrorCode::kIo, "cannot write " + path.string() + ": " + e.what()};
  }
  if (!ok) return {ErrorCode::kIo, "cannot write " + path.string() + " (imwrite failed)"};
  return Status::ok();
}

cv::Mat readImageNoThrow(const fs::path& path) {
  try {
    return cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return {};
  }
}

/// Grid (row-major, iy up) -> image (row 0 = top = largest iy).
template <typename T>
void copyFlipped(const T* values, int size_x, int size_y, cv::Mat* image) {
  for (int r = 0; r < size_y; ++r) {
    const T* src = values + static_cast<std::size_t>(size_y - 1 - r) * size_x;
    std::copy(src, src + size_x, image->ptr<T>(r));
  }
}

template <typename T>
GridImage<T> gridFromImage(const cv::Mat& image) {
  GridImage<T> grid;
  grid.size_x = image.cols;
  grid.size_y = image.rows;
  grid.values.resize(static_cast<std::size_t>(image.cols) * image.rows);
  for (int r = 0; r < image.rows; ++r) {
    const T* src = image.ptr<T>(r);
    std::copy(src, src + image.cols,
              grid.values.data() + static_cast<std::size_t>(image.rows - 1 - r) * image.cols);
  }
  return grid;
}

int openCvColourMap(ColourMap map) {
  switch (map) {
    case ColourMap::kTurbo:
      return cv::COLORMAP_TURBO;
    case ColourMap::kViridis:
      return cv::COLORMAP_VIRIDIS;
  }
  return cv::COLORMAP_TURBO;
}

/// 256 BGR entries of the colour map.
cv::Mat colourLookup(ColourMap map) {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, openCvColourMap(map));
  return lut;
}

std::string formatValue(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", v);
  return buffer;
}

}  // namespace

GridBox boundingBoxOfMask(const std::uint8_t* mask, int size_x, int size_y, int margin_cells) {
  if (mask == nullptr || size_x <= 0 || size_y <= 0 || margin_cells < 0) return {};
  int min_x = size_x;
  int max_x = -1;
  int min_y = size_y;
  int max_y = -1;
  for (int iy = 0; iy < size_y; ++iy) {
    const std::uint8_t* row = mask + static_cast<std::size_t>(iy) * size_x;
    for (int ix = 0; ix < size_x; ++ix) {
      if (row[ix] == 0) continue;
      min_x = std::min(min_x, ix);
      max_x = std::max(max_x, ix);
      min_y = std::min(min_y, iy);
      max_y = std::max(max_y, iy);
    }
  }
  if (max_x < 0) return {};
  GridBox box;
  box.x0 = std::max(0, min_x - margin_cells);
  box.y0 = std::max(0, min_y - margin_cells);
  box.size_x = std::min(size_x - 1, max_x + margin_cells) - box.x0 + 1;
  box.size_y = std::min(size_y - 1, max_y + margin_cells) - box.y0 + 1;
  return box;
}

template <typename T>
Expected<std::vector<T>> cropToBoundingBox(const T* values, int size_x, int size_y,
                                           const GridBox& box) {
  if (Status s = checkGridArgs(values, size_x, size_y, "cropToBoundingBox: grid"); !s) return s;
  if (box.empty() || box.x0 < 0 || box.y0 < 0 || box.x0 + box.size_x > size_x ||
      box.y0 + box.size_y > size_y) {
    return Status{ErrorCode::kInvalidArgument,
                  "cropToBoundingBox: box x0=" + std::to_string(box.x0) +
                      " y0=" + std::to_string(box.y0) + " size " + std::to_string(box.size_x) +
                      "x" + std::to_string(box.size_y) + " is empty or not inside the " +
                      std::to_string(size_x) + "x" + std::to_string(size_y) + " grid"};
  }
  std::vector<T> out(static_cast<std::size_t>(box.size_x) * box.size_y);
  for (int iy = 0; iy < box.size_y; ++iy) {
    const T* src = values + static_cast<std::size_t>(box.y0 + iy) * size_x + box.x0;
    std::copy(src, src + box.size_x, out.data() + static_cast<std::size_t>(iy) * box.size_x);
  }
  return out;
}

template Expected<std::vector<float>> cropToBoundingBox<float>(const float*, int, int,
                                                               const GridBox&);
template Expected<std::vector<std::uint8_t>> cropToBoundingBox<std::uint8_t>(const std::uint8_t*,
                                                                             int, int,
                                                                             const GridBox&);

Status writeFloatGridTiff(const std::filesystem::path& path, const float* values, int size_x,
                          int size_y) {
  if (Status s = checkGridArgs(values, size_x, size_y, "writeFloatGridTiff: values"); !s) return s;
  if (Status s = checkOutputPath(path, {".tif", ".tiff"}); !s) return s;
  cv::Mat image(size_y, size_x, CV_32FC1);
  copyFlipped(values, size_x, size_y, &image);
  return writeImage(path, image);
}

Expected<GridImage<float>> readFloatGridTiff(const std::filesystem::path& path) {
  const cv::Mat image = readImageNoThrow(path);
  if (image.empty()) return Status{ErrorCode::kIo, "cannot read " + path.string()};
  if (image.type() != CV_32FC1) {
    return Status{ErrorCode::kParse, path.string() +
                                         " is not a single-channel float32 image (write it with "
                                         "writeFloatGridTiff)"};
  }
  return gridFromImage<float>(image);
}

Status writeMaskPng(const std::filesystem::path& path, const std::uint8_t* mask01, int size_x,
                    int size_y) {
  if (Status s = checkGridArgs(mask01, size_x, size_y, "writeMaskPng: mask"); !s) return s;
  if (Status s = checkOutputPath(path, {".png"}); !s) return s;
  const std::size_t n = static_cast<std::size_t>(size_x) * size_y;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask01[i] > 1) {
      return {ErrorCode::kInvalidArgument, "writeMaskPng: cell " + std::to_string(i) +
                                               " has value " + std::to_string(mask01[i]) +
                                               "; a mask holds only 0 and 1"};
    }
  }
  cv::Mat image(size_y, size_x, CV_8UC1);
  for (int r = 0; r < size_y; ++r) {
    const std::uint8_t* src = mask01 + static_cast<std::size_t>(size_y - 1 - r) * size_x;
    std::uint8_t* dst = image.ptr<std::uint8_t>(r);
    for (int ix = 0; ix < size_x; ++ix) dst[ix] = src[ix] != 0 ? 255 : 0;
  }
  return writeImage(path, image);
}

Expected<GridImage<std::uint8_t>> readMaskPng(const std::filesystem::path& path) {
  const cv::Mat image = readImageNoThrow(path);
  if (image.empty()) return Status{ErrorCode::kIo, "cannot read " + path.string()};
  if (image.type() != CV_8UC1) {
    return Status{ErrorCode::kParse, path.string() + " is not an 8-bit grey image"};
  }
  GridImage<std::uint8_t> grid = gridFromImage<std::uint8_t>(image);
  for (std::uint8_t& v : grid.values) v = v >= 128 ? 1 : 0;
  return grid;
}

std::array<std::uint8_t, 3> colourMapRgb(ColourMap map, std::uint8_t index) {
  const cv::Mat lut = colourLookup(map);
  const cv::Vec3b bgr = lut.at<cv::Vec3b>(0, index);
  return {bgr[2], bgr[1], bgr[0]};
}

Status writeFalseColourPng(const std::filesystem::path& path, const float* values, int size_x,
                           int size_y, const std::uint8_t* valid_mask,
                           const FalseColourOptions& options) {
  if (Status s = checkGridArgs(values, size_x, size_y, "writeFalseColourPng: values"); !s) return s;
  if (options.pixels_per_cell < 1 || options.pixels_per_cell > kMaxPixelsPerCell) {
    return {ErrorCode::kInvalidArgument,
            "writeFalseColourPng: pixels_per_cell must be 1.." + std::to_string(kMaxPixelsPerCell)};
  }
  if (options.fixed_range &&
      (!std::isfinite(options.range_min) || !std::isfinite(options.range_max) ||
       options.range_max < options.range_min)) {
    return {ErrorCode::kInvalidArgument,
            "writeFalseColourPng: a fixed range needs finite range_min <= range_max"};
  }
  if (Status s = checkOutputPath(path, {".png"}); !s) return s;

  const std::size_t n = static_cast<std::size_t>(size_x) * size_y;
  auto valid = [&](std::size_t i) {
    return (valid_mask == nullptr || valid_mask[i] != 0) && std::isfinite(values[i]);
  };
  double lo = options.range_min;
  double hi = options.range_max;
  if (!options.fixed_range) {
    lo = std::numeric_limits<double>::infinity();
    hi = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      if (!valid(i)) continue;
      lo = std::min(lo, static_cast<double>(values[i]));
      hi = std::max(hi, static_cast<double>(values[i]));
    }
    if (lo > hi) lo = hi = 0.0;  // nothing valid: every cell is drawn as unknown
  }

  const cv::Mat lut = colourLookup(options.colour_map);
  const cv::Vec3b unknown_bgr(options.unknown_rgb[2], options.unknown_rgb[1],
                              options.unknown_rgb[0]);
  const int ppc = options.pixels_per_cell;
  const int map_w = size_x * ppc;
  const int map_h = size_y * ppc;
  const int image_w = options.colour_bar ? map_w + kColourBarPanelWidthPx : map_w;
  const int image_h = options.colour_bar ? std::max(map_h, kColourBarMinHeightPx) : map_h;
  cv::Mat image(image_h, image_w, CV_8UC3, cv::Scalar(255, 255, 255));

  auto lutIndex = [&](double v) {
    if (hi <= lo) return 128;
    const double t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    return static_cast<int>(std::lround(255.0 * t));
  };
  for (int iy = 0; iy < size_y; ++iy) {
    const int r0 = (size_y - 1 - iy) * ppc;
    for (int ix = 0; ix < size_x; ++ix) {
      const std::size_t i = static_cast<std::size_t>(iy) * size_x + ix;
      const cv::Vec3b colour = valid(i) ? lut.at<cv::Vec3b>(0, lutIndex(values[i])) : unknown_bgr;
      for (int dr = 0; dr < ppc; ++dr) {
        cv::Vec3b* row = image.ptr<cv::Vec3b>(r0 + dr) + ix * ppc;
        for (int dc = 0; dc < ppc; ++dc) row[dc] = colour;
      }
    }
  }

  if (options.colour_bar) {
    const int margin = 8;
    const int bar_x0 = map_w + 8;
    const int bar_w = 14;
    const int bar_top = margin;
    const int bar_bottom = image_h - margin - 1;  // inclusive
    const int bar_h = bar_bottom - bar_top + 1;
    for (int y = bar_top; y <= bar_bottom; ++y) {
      // Top of the bar = high end of the range.
      const double t = bar_h > 1 ? static_cast<double>(bar_bottom - y) / (bar_h - 1) : 0.5;
      const cv::Vec3b colour = lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(255.0 * t)));
      for (int x = bar_x0; x < bar_x0 + bar_w; ++x) image.at<cv::Vec3b>(y, x) = colour;
    }
    const cv::Scalar black(0, 0, 0);
    const int text_x = bar_x0 + bar_w + 4;
    cv::putText(image, formatValue(hi), cv::Point(text_x, bar_top + 10), cv::FONT_HERSHEY_PLAIN,
                0.9, black, 1, cv::LINE_AA);
    cv::putText(image, formatValue(lo), cv::Point(text_x, bar_bottom), cv::FONT_HERSHEY_PLAIN, 0.9,
                black, 1, cv::LINE_AA);
  }
  return writeImage(path, image);
}

}  // namespace divnav::io
