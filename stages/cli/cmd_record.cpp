// `divnav record --out FILE.mcap [--topics a,b] [--duration S]` and `divnav replay FILE.mcap
// [--rate X | --max]`: the pipeline's DDS topics to and from MCAP (stages/record), raw CDR
// samples with the IDL as schema, so Foxglove opens the file and two runs can see the same input.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <thread>

#include "command_registry.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/record/recorder.hpp"
#include "divnav/record/replayer.hpp"
#include "divnav/runtime/shutdown.hpp"

namespace {

using namespace divnav;

Expected<mcap::Compression> parseCompression(const std::string& s) {
  if (s == "zstd") return mcap::Compression::kZstd;
  if (s == "lz4") return mcap::Compression::kLz4;
  if (s == "none") return mcap::Compression::kNone;
  return Status(ErrorCode::kInvalidArgument, "--compression: zstd, lz4 or none");
}

struct RecordCli {
  record::RecordOptions record;
  std::string compression = "zstd";
  double duration_s = 0.0;
  host::DdsOptions dds;
};

int runRecord(RecordCli& o) {
  auto c = parseCompression(o.compression);
  if (!c) {
    spdlog::error("record: {}", c.status().message());
    return 2;
  }
  o.record.compression = *c;
  auto session = host::openDdsSession(o.dds, "record");
  if (!session) {
    spdlog::error("record: {}", session.status().toString());
    return 1;
  }
  runtime::installShutdownHandlers();
  auto rec = record::Recorder::start(session->participant, o.record);
  if (!rec) {
    spdlog::error("{}", rec.status().toString());
    return 2;
  }
  std::printf("record: recording %s into %s%s (Ctrl-C stops)\n",
              o.record.topics.empty() && o.record.ros2_topics.empty() ? "every pipeline topic"
                                                                      : "the given topics",
              o.record.out_path.c_str(),
              o.duration_s > 0 ? (" for " + std::to_string(o.duration_s) + " s").c_str() : "");
  const auto t0 = std::chrono::steady_clock::now();
  while (!runtime::shutdownRequested()) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.duration_s > 0 && s >= o.duration_s) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  auto r = (*rec)->stop();
  if (!r) {
    spdlog::error("record: {}", r.status().toString());
    return 1;
  }
  std::uint64_t n = 0;
  for (const auto& [t, k] : r->messages) n += k;
  std::printf("record: %llu messages, %.1f MB in %.1f s into %s\n",
              static_cast<unsigned long long>(n), static_cast<double>(r->bytes) / 1e6, r->seconds,
              o.record.out_path.c_str());
  for (const auto& [t, k] : r->messages) {
    if (k > 0) std::printf("  %-20s %llu\n", t.c_str(), static_cast<unsigned long long>(k));
  }
  return 0;
}

void setupRecord(CLI::App& app) {
  auto o = std::make_shared<RecordCli>();
  auto* cmd = app.add_subcommand("record", "Record the pipeline's DDS topics into an MCAP file");
  cmd->add_option("--out", o->record.out_path, "MCAP file to write")->required();
  cmd->add_option("--topics", o->record.topics,
                  "The pipeline's topics (default: all, or none with --ros2-topics), e.g. "
                  "observation,action")
      ->delimiter(',');
  cmd->add_option("--ros2-topics", o->record.ros2_topics,
                  "A ROS 2 robot's topics as NAME=TYPE, e.g. /odom=nav_msgs/msg/Odometry "
                  "(ros2 profile, ros2msg schemas, as rosbag2 records them)")
      ->delimiter(',');
  cmd->add_option("--duration", o->duration_s, "Seconds to record (0: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--compression", o->compression, "zstd | lz4 | none")->capture_default_str();
  cmd->add_option("--domain", o->dds.domain, "DDS domain id (default: $DIVNAV_DDS_DOMAIN)");
  cmd->add_option("--dds-config", o->dds.config_path,
                  "Cyclone XML (default: $DIVNAV_DDS_CONFIG, else CYCLONEDDS_URI)");
  cmd->callback([o] { cli::setExitCode(runRecord(*o)); });
}

struct ReplayCli {
  record::ReplayOptions replay;
  host::DdsOptions dds;
};

int runReplay(ReplayCli& o) {
  auto session = host::openDdsSession(o.dds, "replay");
  if (!session) {
    spdlog::error("replay: {}", session.status().toString());
    return 1;
  }
  runtime::installShutdownHandlers();
  std::atomic<bool> stop{false};
  std::thread watch([&stop] {
    while (!stop.load()) {
      if (runtime::shutdownRequested()) stop.store(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  auto r = record::replay(session->participant, o.replay, &stop);
  stop.store(true);
  watch.join();
  if (!r) {
    spdlog::error("replay: {}", r.status().toString());
    return 1;
  }
  std::uint64_t n = 0;
  for (const auto& [t, k] : r->published) n += k;
  std::printf(
      "replay: %llu messages in %.1f s (recorded over %.1f s)%s\n",
      static_cast<unsigned long long>(n), r->seconds, r->recorded_seconds,
      r->rejected ? (", " + std::to_string(r->rejected) + " malformed not sent").c_str() : "");
  for (const auto& [t, k] : r->published) {
    std::printf("  %-20s %llu\n", t.c_str(), static_cast<unsigned long long>(k));
  }
  for (const auto& [t, why] : r->skipped) std::printf("  skipped %s: %s\n", t.c_str(), why.c_str());
  return 0;
}

void setupReplay(CLI::App& app) {
  auto o = std::make_shared<ReplayCli>();
  auto* cmd = app.add_subcommand("replay", "Publish an MCAP recording back onto the DDS topics");
  cmd->add_option("file", o->replay.in_path, "MCAP file (from divnav record)")->required();
  auto* rate = cmd->add_option("--rate", o->replay.rate, "Speed factor (2: twice as fast)")
                   ->check(CLI::PositiveNumber)
                   ->capture_default_str();
  cmd->add_flag("--max", o->replay.max_speed, "As fast as possible")->excludes(rate);
  cmd->add_option("--topics", o->replay.topics, "Only these topics")->delimiter(',');
  cmd->add_flag("--restamp", o->replay.restamp,
                "Move ROS 2 header stamps to now (as a live robot's stream)");
  cmd->add_option("--discovery-wait-s", o->replay.discovery_wait_s,
                  "Wait for each writer's readers before sending")
      ->capture_default_str();
  cmd->add_option("--domain", o->dds.domain, "DDS domain id (default: $DIVNAV_DDS_DOMAIN)");
  cmd->add_option("--dds-config", o->dds.config_path,
                  "Cyclone XML (default: $DIVNAV_DDS_CONFIG, else CYCLONEDDS_URI)");
  cmd->callback([o] { cli::setExitCode(runReplay(*o)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupRecord);
DIVNAV_CLI_COMMAND(setupReplay);
