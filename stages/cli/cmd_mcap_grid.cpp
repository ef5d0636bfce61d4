// `divnav mcap-grid FILE.mcap --topic /divnav/navigable --out grid.png`: draws a
// nav_msgs/OccupancyGrid recorded in an MCAP file (by `divnav record --ros2-topics`, or rosbag2)
// as a PNG, the way rviz shows a map: free white, occupied black, unknown grey (or S_comb-like
// 0-100 values in false colour, --palette heat). World +y up. The last message of the topic, or
// the N-th (--index).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command_registry.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/serialized.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/io/map_layer_image.hpp"
#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/ros2/ros2_types.hpp"

namespace {

using namespace divnav;

struct McapGridCli {
  std::string in_path, topic = "/divnav/navigable", out_path, palette = "occupancy";
  long index = -1;  ///< -1: the last
  int pixels_per_cell = 2;
  bool crop = true;
  host::DdsOptions dds;
};

int runMcapGrid(McapGridCli& o) {
  if (o.palette != "occupancy" && o.palette != "heat") {
    spdlog::error("mcap-grid: --palette: occupancy or heat");
    return 2;
  }
  auto reader = mcap::Reader::open(o.in_path);
  if (!reader) {
    spdlog::error("mcap-grid: {}", reader.status().toString());
    return 1;
  }
  auto session = host::openDdsSession(o.dds, "mcap-grid");  // only for the CDR reader's topic
  if (!session) {
    spdlog::error("mcap-grid: {}", session.status().toString());
    return 1;
  }
  auto topic =
      dds::Topic<nav_msgs_msg_dds__OccupancyGrid_>::create(session->participant, "rt/mcap_grid");
  if (!topic) {
    spdlog::error("mcap-grid: {}", topic.status().toString());
    return 1;
  }
  dds::Sample<nav_msgs_msg_dds__OccupancyGrid_> grid;
  long seen = 0;
  bool have = false;
  mcap::MessageView m;
  for (;;) {
    auto got = (*reader)->next(m);
    if (!got) {
      spdlog::error("mcap-grid: {}", got.status().toString());
      return 1;
    }
    if (!*got) break;
    const mcap::Channel& ch = (*reader)->channels().at(m.channel_id);
    if (ch.topic != o.topic) continue;
    const auto s = (*reader)->schemas().find(ch.schema_id);
    if (s == (*reader)->schemas().end() || s->second.name != "nav_msgs/msg/OccupancyGrid" ||
        ch.message_encoding != "cdr") {
      spdlog::error("mcap-grid: {} is not a nav_msgs/msg/OccupancyGrid (cdr) channel", o.topic);
      return 2;
    }
    if (o.index >= 0 && seen++ != o.index) continue;
    if (Status st = dds::deserializeSample(*topic, m.data, m.size, grid.get()); !st) {
      spdlog::error("mcap-grid: message {} on {}: {}", seen, o.topic, st.message());
      return 1;
    }
    have = true;
    if (o.index >= 0) break;
  }
  if (!have) {
    spdlog::error("mcap-grid: no{} OccupancyGrid on {} in {}",
                  o.index >= 0 ? (" #" + std::to_string(o.index)).c_str() : "", o.topic, o.in_path);
    return 2;
  }
  const auto& g = grid.get();
  const int w = static_cast<int>(g.info.width), h = static_cast<int>(g.info.height);
  if (w <= 0 || h <= 0 || g.data._length != static_cast<std::uint32_t>(w) * h) {
    spdlog::error("mcap-grid: the grid's data ({} values) does not fit {} x {}", g.data._length, w,
                  h);
    return 1;
  }
  std::vector<std::uint8_t> known(g.data._length);
  for (std::size_t i = 0; i < known.size(); ++i) known[i] = g.data._buffer[i] >= 0 ? 1 : 0;
  io::GridBox box{0, 0, w, h};
  if (o.crop) box = io::boundingBoxOfMask(known.data(), w, h, 4);
  if (box.empty()) box = {0, 0, w, h};
  std::vector<float> values(static_cast<std::size_t>(box.size_x) * box.size_y);
  std::vector<std::uint8_t> valid(values.size());
  for (int y = 0; y < box.size_y; ++y) {
    for (int x = 0; x < box.size_x; ++x) {
      const std::int8_t v = g.data._buffer[(box.y0 + y) * w + box.x0 + x];
      values[static_cast<std::size_t>(y) * box.size_x + x] = static_cast<float>(v);
      valid[static_cast<std::size_t>(y) * box.size_x + x] = v >= 0 ? 1 : 0;
    }
  }
  Status written;
  if (o.palette == "heat") {
    io::FalseColourOptions fo;
    fo.fixed_range = true;
    fo.range_min = 0.0f;
    fo.range_max = 100.0f;
    fo.pixels_per_cell = o.pixels_per_cell;
    written = io::writeFalseColourPng(o.out_path, values.data(), box.size_x, box.size_y,
                                      valid.data(), fo);
  } else {
    // As rviz: 0 free (white) .. 100 occupied (black), unknown grey; +y up.
    cv::Mat image(box.size_y, box.size_x, CV_8UC1);
    for (int y = 0; y < box.size_y; ++y) {
      for (int x = 0; x < box.size_x; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * box.size_x + x;
        image.at<std::uint8_t>(box.size_y - 1 - y, x) =
            valid[i] ? static_cast<std::uint8_t>(255 - values[i] * 255.0f / 100.0f) : 160;
      }
    }
    cv::Mat big;
    cv::resize(image, big, cv::Size(), o.pixels_per_cell, o.pixels_per_cell, cv::INTER_NEAREST);
    written = cv::imwrite(o.out_path, big)
                  ? Status::ok()
                  : Status(ErrorCode::kIo, "cannot write " + o.out_path + " (imwrite failed)");
  }
  if (!written) {
    spdlog::error("mcap-grid: {}", written.toString());
    return 1;
  }
  std::printf(
      "mcap-grid: %s (%d x %d cells of %.3f m, origin (%.2f, %.2f), frame '%s'), cells "
      "[%d, %d) x [%d, %d) drawn into %s\n",
      o.topic.c_str(), w, h, g.info.resolution, g.info.origin.position.x, g.info.origin.position.y,
      g.header.frame_id != nullptr ? g.header.frame_id : "", box.x0, box.x0 + box.size_x, box.y0,
      box.y0 + box.size_y, o.out_path.c_str());
  return 0;
}

void setupMcapGrid(CLI::App& app) {
  auto o = std::make_shared<McapGridCli>();
  auto* cmd = app.add_subcommand("mcap-grid",
                                 "Draw a nav_msgs/OccupancyGrid recorded in an MCAP file as a PNG");
  cmd->add_option("file", o->in_path, "MCAP file")->required();
  cmd->add_option("--topic", o->topic, "The grid's ROS 2 topic")->capture_default_str();
  cmd->add_option("--out", o->out_path, "PNG to write")->required();
  cmd->add_option("--index", o->index, "The N-th message of the topic (default: the last)");
  cmd->add_option("--palette", o->palette, "occupancy (rviz) | heat (0-100 false colour)")
      ->capture_default_str();
  cmd->add_option("--pixels-per-cell", o->pixels_per_cell, "Pixels per cell")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_flag("!--no-crop", o->crop, "Draw the whole grid, not just its known part");
  cmd->add_option("--dds-config", o->dds.config_path,
                  "Cyclone XML (only for the CDR reader's topic; nothing is sent)");
  cmd->add_option("--domain", o->dds.domain, "DDS domain id (default: $DIVNAV_DDS_DOMAIN)");
  cmd->callback([o] { cli::setExitCode(runMcapGrid(*o)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupMcapGrid);
