#pragma once
/// @file process_host.hpp
/// Runs a set of stages in one process: builds a Bus, creates the stages from config (stage
/// registry), connects them, bridges the topics to DDS (unless in-process only), runs each stage
/// on its own StageThread, publishes every stage's health on divnav/stage_health, and stops
/// gracefully on SIGINT/SIGTERM (the update stage checkpoints in stop()).
///
/// Process config (YAML map):
///   name: offboard                  # process name (logs, the bridge's health entry)
///   host: offboard-pc               # optional: the layout's host name, reported in health
///   test_clock_offset_ms: 0         # TEST ONLY: the health wall stamps this far off (skew test)
///   dds:                            # omit or enabled: false for in-process only
///     enabled: true
///     domain: 0                     # default: $DIVNAV_DDS_DOMAIN, else Cyclone's default
///     config: deploy/cyclone/loopback.xml   # default: $DIVNAV_DDS_CONFIG, else CYCLONEDDS_URI
///   bridge: {durable_depth: 256, chunk_cells: 1024, max_blocking_ms: 1000,
///            shared_memory_qos: false,   # true: QoS iceoryx accepts (BridgeOptions)
///            shared_memory_sensors_only: false,   # with it: only the sensor topics
///            send_thread_per_topic: true}         # false: one send thread per process
///     # TEST ONLY, fault injection: test_send_fault: {topic: cell_measurements, delay_ms: 500,
///     #   reorder_every: 4} (BridgeOptions::test_send_fault)
///   rt: {mlockall: true, priority: 10, cpus: [1], malloc_keep: true}   # realtime.hpp
///   health_period_ms: 500
///   stages:                         # stage configs (stage_registry.hpp), `type` required
///     - {type: integrate, period_ms: 625, map: {preset: sim}}

#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "divnav/bridge/bridge.hpp"
#include "divnav/core/status.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/stage.hpp"
#include "divnav/dataflow/stage_thread.hpp"
#include "divnav/dds/health_publisher.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/realtime.hpp"
#include "divnav/runtime/clock.hpp"

namespace divnav::host {

struct DdsOptions {
  bool enabled = true;
  int domain = -1;          ///< -1: $DIVNAV_DDS_DOMAIN or Cyclone's default domain.
  std::string config_path;  ///< Empty: $DIVNAV_DDS_CONFIG or CYCLONEDDS_URI.
};

/// A DDS domain (from a config file, if given) and a participant on it.
struct DdsSession {
  dds::Domain domain;  ///< Empty without a config file (the default domain from CYCLONEDDS_URI).
  dds::Participant participant;
  int domain_id = -1;
};

/// This build's version: "<project version>+<git commit at configure time>" (health topic).
const char* divnavVersion() noexcept;
/// FNV-1a of `config` emitted as YAML, without `dds.config` (the Cyclone file is per host): the
/// same for the launcher that wrote a process config and the process that read it back (reported
/// on the health topic, compared across hosts).
std::uint64_t configDigest(const YAML::Node& config);

/// Opens the session `options` describe, with the environment defaults; `who` names the caller
/// in the log line.
Expected<DdsSession> openDdsSession(const DdsOptions& options, const std::string& who);

/// The `dds:` map of a process or layout config (keys enabled, domain, config).
Expected<DdsOptions> parseDdsOptions(const YAML::Node& node, const std::string& where);

class ProcessHost {
 public:
  /// Parses the config and creates the stages (nothing runs yet). Bad config: a clear error.
  static Expected<std::unique_ptr<ProcessHost>> create(const YAML::Node& config,
                                                       const graph::StageRegistry& registry);
  ~ProcessHost();
  ProcessHost(const ProcessHost&) = delete;
  ProcessHost& operator=(const ProcessHost&) = delete;

  /// connect() every stage, attach the bridges, freeze, start() every stage, start the threads.
  Status start();
  /// Blocks until the shutdown flag is set (SIGINT/SIGTERM), publishing health periodically.
  void runUntilShutdown();
  /// Stops the stage threads (each runs its stop()), then the bridges (flushing the writers).
  void stop();

  const std::string& name() const noexcept { return name_; }
  const std::vector<std::unique_ptr<dataflow::Stage>>& stages() const noexcept { return stages_; }
  dataflow::Bus& bus() noexcept { return bus_; }
  const bridge::BridgeSet* bridges() const noexcept { return bridges_.get(); }

 private:
  ProcessHost() = default;
  void publishHealth(divnav_msg_StageState state);

  std::string name_ = "process";
  std::string host_;
  std::uint64_t config_digest_ = 0;
  std::int64_t test_clock_offset_ns_ = 0;  ///< TEST ONLY (`test_clock_offset_ms`).
  DdsOptions dds_;
  RealtimeOptions rt_;
  bridge::BridgeOptions bridge_options_;
  std::int64_t health_period_ns_ = 500'000'000;
  runtime::SteadyClock clock_;
  dataflow::Bus bus_;
  std::vector<std::unique_ptr<dataflow::Stage>> stages_;
  std::vector<std::unique_ptr<dataflow::StageThread>> threads_;
  runtime::StageHealth bridge_health_;
  DdsSession dds_session_;
  std::unique_ptr<bridge::BridgeSet> bridges_;
  std::vector<dds::HealthPublisher> health_;
  bool started_ = false;
  bool stopped_ = false;
};

/// Reads a YAML file (kIo / kParse with the file name on failure).
Expected<YAML::Node> loadYamlFile(const std::string& path);

}  // namespace divnav::host
