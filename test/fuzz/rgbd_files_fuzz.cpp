// RGB-D dataset text files (io/rgbd_sequence.hpp): byte 0 picks the file, the rest is its text --
// 0: slambook2 pose.txt, 1: Open3D trajectory.log, 2: camera intrinsics JSON
// (camera_primesense.json or an override). The images are decoded by OpenCV and not fuzzed here.
#include <string>

#include "divnav/io/rgbd_sequence.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  divnav::fuzz::quietLogs();
  if (size < 1) return 0;
  const std::string text(divnav::fuzz::asText(data + 1, size - 1));
  switch (data[0] % 3) {
    case 0:
      (void)divnav::io::parseRgbdPoses(divnav::io::RgbdFormat::kSlambook2, text, "pose.txt");
      break;
    case 1:
      (void)divnav::io::parseRgbdPoses(divnav::io::RgbdFormat::kOpen3d, text, "trajectory.log");
      break;
    default:
      (void)divnav::io::parseCameraIntrinsicsJson(text, "camera_primesense.json");
      break;
  }
  return 0;
}
