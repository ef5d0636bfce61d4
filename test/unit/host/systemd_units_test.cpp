// `divnav deploy systemd`'s files (stages/host/systemd_units): one service per process of the
// host, its config, and the host's target; checked by reading them back, and by
// `systemd-analyze verify` where the machine has it.
#include "divnav/host/systemd_units.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "divnav/host/launcher.hpp"

namespace divnav::host {
namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kLayout =
    "{name: robot offboard, restart_limit: 3, stop_timeout_ms: 4500,"
    " dds: {domain: 7, config: deploy/cyclone/robot_lan.xml}, processes: ["
    "{name: robot, host: robot, rt: {mlockall: true, priority: 10, cpus: [1, 2]},"
    " stages: [{type: integrate}, {type: update}]},"
    "{name: offboard, host: offboard, stages: [{type: query}]}]}";

TEST(SystemdUnits, OneServicePerProcessOfTheHostAndItsTarget) {
  const fs::path out = fs::temp_directory_path() / ("divnav_units_" + std::to_string(::getpid()));
  fs::remove_all(out);
  SystemdOptions o;
  o.host = "robot";
  o.out_dir = out.string();
  o.executable = "/usr/bin/true";
  o.base_dir = "/opt/divnav";
  auto files = writeSystemdUnits(YAML::Load(kLayout), o);
  ASSERT_TRUE(files.hasValue()) << files.status().toString();
  ASSERT_EQ(files->size(), 3u);  // robot.yaml, its service, the target
  EXPECT_FALSE(fs::exists(out / "offboard.yaml"));

  const std::string service = readAll(out / "divnav-robot-offboard-robot.service");
  for (const std::string& line :
       {"ExecStart=/usr/bin/true process --config " + (out / "robot.yaml").string(),
        std::string("Restart=on-failure"), std::string("RestartPreventExitStatus=78"),
        std::string("StartLimitBurst=3"), std::string("TimeoutStopSec=5"),
        std::string("Environment=CYCLONEDDS_URI=file:///opt/divnav/deploy/cyclone/robot_lan.xml"),
        std::string("LimitMEMLOCK=infinity"), std::string("LimitRTPRIO=10"),
        std::string("CPUAffinity=1 2"), std::string("(integrate, update)"),
        std::string("WantedBy=divnav-robot-offboard-robot.target")}) {
    EXPECT_NE(service.find(line), std::string::npos) << line << "\n" << service;
  }
  const std::string target = readAll(out / "divnav-robot-offboard-robot.target");
  EXPECT_NE(target.find("Wants=divnav-robot-offboard-robot.service"), std::string::npos) << target;
  EXPECT_NE(target.find("WantedBy=multi-user.target"), std::string::npos) << target;

  // The config is the launcher's, with the Cyclone path made absolute.
  const YAML::Node cfg = YAML::LoadFile((out / "robot.yaml").string());
  EXPECT_EQ(cfg["name"].as<std::string>(), "robot");
  EXPECT_EQ(cfg["host"].as<std::string>(), "robot");
  EXPECT_EQ(cfg["dds"]["config"].as<std::string>(), "/opt/divnav/deploy/cyclone/robot_lan.xml");
  EXPECT_EQ(cfg["stages"].size(), 2u);

  if (std::system("command -v systemd-analyze > /dev/null 2>&1") == 0) {
    const std::string cmd = "cd " + out.string() +
                            " && SYSTEMD_LOG_LEVEL=err systemd-analyze verify --man=no "
                            "./divnav-robot-offboard-robot.service > verify.log 2>&1";
    const int rc = std::system(cmd.c_str());
    EXPECT_EQ(rc, 0) << readAll(out / "verify.log");
  }
  fs::remove_all(out);
}

TEST(SystemdUnits, ALayoutWithANetworkMapGetsItsHostsCycloneConfig) {
  const fs::path out =
      fs::temp_directory_path() / ("divnav_units_net" + std::to_string(::getpid()));
  fs::remove_all(out);
  SystemdOptions o;
  o.host = "offboard";
  o.out_dir = out.string();
  o.executable = "/usr/bin/true";
  auto files = writeSystemdUnits(
      YAML::Load("{name: two, network: {hosts: {robot: {address: 10.0.0.1, interface: eth0}, "
                 "offboard: {address: 10.0.0.2, interface: wlan0}}}, processes: ["
                 "{name: robot, host: robot, stages: [{type: integrate}]},"
                 "{name: offboard, host: offboard, stages: [{type: query}]}]}"),
      o);
  ASSERT_TRUE(files.hasValue()) << files.status().toString();
  const std::string xml = readAll(out / "cyclone.xml");
  EXPECT_NE(xml.find("<NetworkInterface name=\"wlan0\"/>"), std::string::npos) << xml;
  const std::string service = readAll(out / "divnav-two-offboard.service");
  EXPECT_NE(service.find("CYCLONEDDS_URI=file://" + (out / "cyclone.xml").string()),
            std::string::npos)
      << service;
  EXPECT_EQ(YAML::LoadFile((out / "offboard.yaml").string())["dds"]["config"].as<std::string>(),
            (out / "cyclone.xml").string());
  fs::remove_all(out);
}

TEST(SystemdUnits, BadRequestsAreErrorsAndWriteNothing) {
  const fs::path out =
      fs::temp_directory_path() / ("divnav_units_bad" + std::to_string(::getpid()));
  fs::remove_all(out);
  SystemdOptions o;
  o.out_dir = out.string();
  o.executable = "/usr/bin/true";
  o.host = "nowhere";
  EXPECT_EQ(writeSystemdUnits(YAML::Load(kLayout), o).status().code(), ErrorCode::kInvalidArgument);
  o.host = "robot";
  o.executable = "divnav";  // relative: systemd needs an absolute path
  EXPECT_FALSE(writeSystemdUnits(YAML::Load(kLayout), o));
  o.executable = "/usr/bin/true";
  EXPECT_FALSE(writeSystemdUnits(YAML::Load("{processes: 3}"), o));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(unitNamePart("robot offboard/1"), "robot-offboard-1");
}

}  // namespace
}  // namespace divnav::host
