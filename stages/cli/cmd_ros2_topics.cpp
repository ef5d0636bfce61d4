// `divnav ros2-topics [--seconds S] [--expect NAME=TYPE,...]`: what a ROS 2 robot publishes, as DDS
// discovery sees it (topic, type, QoS, whether divnav has the type), and a check of the topics a
// ros2_ingest config expects: to check the wiring before a run (docs/ros2.md).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>

#include "command_registry.hpp"
#include "divnav/host/process_host.hpp"
#include "divnav/record/ros2_catalog.hpp"
#include "divnav/ros2/topic_survey.hpp"

namespace {

using namespace divnav;

struct Ros2TopicsCli {
  double seconds = 3.0;
  std::vector<std::string> expect;
  host::DdsOptions dds;
};

int runRos2Topics(const Ros2TopicsCli& o) {
  auto session = host::openDdsSession(o.dds, "ros2-topics");
  if (!session) {
    spdlog::error("ros2-topics: {}", session.status().toString());
    return 1;
  }
  auto seen = ros2::surveyTopics(session->participant, o.seconds);
  if (!seen) {
    spdlog::error("ros2-topics: {}", seen.status().toString());
    return 1;
  }
  std::printf("%-44s %-36s %7s %-10s %s\n", "topic", "type", "writers", "qos", "divnav");
  for (const auto& t : *seen) {
    std::printf("%-44s %-36s %7d %-10s %s\n",
                (t.ros_topic.empty() ? t.dds_topic + " (DDS)" : t.ros_topic).c_str(),
                (t.ros_type.empty() ? t.dds_type : t.ros_type).c_str(), t.writers,
                (std::string(t.reliable ? "rel" : "be") + (t.transient_local ? "+tl" : "")).c_str(),
                t.known ? "known" : (t.ros_type.empty() ? "-" : "unknown type"));
  }
  if (seen->empty()) std::printf("(no writers seen in %.1f s)\n", o.seconds);
  int missing = 0;
  for (const std::string& spec : o.expect) {
    const auto eq = spec.find('=');
    const std::string name = spec.substr(0, eq);
    const std::string type =
        eq == std::string::npos ? "" : record::canonicalRos2TypeName(spec.substr(eq + 1));
    const auto it = std::find_if(seen->begin(), seen->end(),
                                 [&](const auto& t) { return t.ros_topic == name; });
    if (it == seen->end()) {
      std::printf("MISSING  %s: no writer seen\n", name.c_str());
      ++missing;
    } else if (!type.empty() && it->ros_type != type) {
      std::printf("WRONG    %s: %s, expected %s\n", name.c_str(), it->ros_type.c_str(),
                  type.c_str());
      ++missing;
    } else {
      std::printf("OK       %s (%s)\n", name.c_str(), it->ros_type.c_str());
    }
  }
  return missing > 0 ? 3 : 0;
}

void setupRos2Topics(CLI::App& app) {
  auto o = std::make_shared<Ros2TopicsCli>();
  auto* cmd = app.add_subcommand(
      "ros2-topics", "List the ROS 2 topics being published (DDS discovery) and check the wiring");
  cmd->add_option("--seconds", o->seconds, "How long to listen")->capture_default_str();
  cmd->add_option("--expect", o->expect,
                  "Topics that must be there, NAME=TYPE (e.g. /odom=nav_msgs/msg/Odometry); "
                  "exit 3 if one is missing or of another type")
      ->delimiter(',');
  cmd->add_option("--domain", o->dds.domain, "DDS domain id (default: $DIVNAV_DDS_DOMAIN)");
  cmd->add_option("--dds-config", o->dds.config_path,
                  "Cyclone XML (default: $DIVNAV_DDS_CONFIG, else CYCLONEDDS_URI)");
  cmd->callback([o] { cli::setExitCode(runRos2Topics(*o)); });
}

}  // namespace

DIVNAV_CLI_COMMAND(setupRos2Topics);
