// `divnav sim-ros2 --out FILE.mcap`: SIMULATION ONLY. Writes a camera stream of the simulated
// house as a ROS 2 robot would record it (sim_ros2_stream.hpp), and prints the ros2_ingest keys
// of its camera mount. Replay it with `divnav replay FILE.mcap --restamp`.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "command_registry.hpp"
#include "divnav/host/process_host.hpp"
#include "sim_ros2_stream.hpp"

namespace {

using namespace divnav;

struct SimRos2Cli {
  cli::SimRos2StreamOptions stream;
  std::string compression = "zstd";
  host::DdsOptions dds;
};

int runSimRos2(SimRos2Cli& o) {
  if (o.compression == "lz4") {
    o.stream.compression = mcap::Compression::kLz4;
  } else if (o.compression == "none") {
    o.stream.compression = mcap::Compression::kNone;
  } else if (o.compression != "zstd") {
    spdlog::error("sim-ros2: --compression: zstd, lz4 or none");
    return 2;
  }
  auto session = host::openDdsSession(o.dds, "sim-ros2");
  if (!session) {
    spdlog::error("sim-ros2: {}", session.status().toString());
    return 1;
  }
  auto r = cli::writeSimRos2Stream(session->participant, o.stream);
  if (!r) {
    spdlog::error("sim-ros2: {}", r.status().toString());
    return 1;
  }
  std::printf(
      "sim-ros2 (SIMULATED house, seed %llu): %d frames of %dx%d every %.3f s into %s\n"
      "  topics: %s (rgb8), %s (32FC1), %s, %s\n"
      "  ros2_ingest camera keys: {camera_x_m: %.17g, camera_y_m: %.17g, camera_z_m: %.17g,\n"
      "    camera_qx: %.17g, camera_qy: %.17g, camera_qz: %.17g, camera_qw: %.17g}\n",
      static_cast<unsigned long long>(o.stream.seed), r->frames, o.stream.image_px,
      o.stream.image_px, o.stream.period_s, o.stream.out_path.c_str(), o.stream.color_topic.c_str(),
      o.stream.depth_topic.c_str(), o.stream.camera_info_topic.c_str(),
      o.stream.odometry_topic.c_str(), r->camera_t_m.x(), r->camera_t_m.y(), r->camera_t_m.z(),
      r->camera_q.x(), r->camera_q.y(), r->camera_q.z(), r->camera_q.w());
  return 0;
}

void setupSimRos2(CLI::App& app) {
  auto o = std::make_shared<SimRos2Cli>();
  auto* cmd = app.add_subcommand(
      "sim-ros2",
      "SIMULATION: write a ROS 2 camera + odometry stream of the simulated house as MCAP");
  cmd->add_option("--out", o->stream.out_path, "MCAP file to write")->required();
  cmd->add_option("--seed", o->stream.seed, "House seed")->capture_default_str();
  cmd->add_option("--scene", o->stream.scene_path, "A scene file instead of the seed's house");
  cmd->add_option("--frames", o->stream.frames, "Frames")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--image-px", o->stream.image_px, "Image width and height")
      ->check(CLI::Range(8, 4096))
      ->capture_default_str();
  cmd->add_option("--hfov-deg", o->stream.hfov_deg, "Horizontal field of view")
      ->capture_default_str();
  cmd->add_option("--period-s", o->stream.period_s, "Seconds between frames")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--compression", o->compression, "zstd | lz4 | none")->capture_default_str();
  cmd->add_option("--domain", o->dds.domain, "DDS domain id (default: $DIVNAV_DDS_DOMAIN)");
  cmd->add_option("--dds-config", o->dds.config_path,
                  "Cyclone XML (only for the serialiser's topics; nothing is sent)");
  cmd->callback([o] { cli::setExitCode(runSimRos2(*o)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupSimRos2);
