#include "divnav/host/process_host.hpp"

#include "divnav/dds/participant_user.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "divnav/core/fnv1a.hpp"
#include "divnav/runtime/host_clock.hpp"
#include "divnav/runtime/shutdown.hpp"

namespace divnav::host {

namespace {

Status bad(const std::string& what) { return Status(ErrorCode::kInvalidArgument, what); }

}  // namespace

Expected<YAML::Node> loadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status(ErrorCode::kIo, "cannot open '" + path + "'");
  try {
    return YAML::Load(in);
  } catch (const YAML::Exception& e) {
    return Status(ErrorCode::kParse, "'" + path + "': " + e.what());
  }
}

Expected<DdsOptions> parseDdsOptions(const YAML::Node& node, const std::string& where) {
  DdsOptions o;
  graph::ConfigFields d(node, where);
  for (Status s :
       {d.get("enabled", o.enabled), d.get("domain", o.domain), d.get("config", o.config_path)}) {
    if (!s) return s;
  }
  if (Status s = d.finish(); !s) return s;
  return o;
}

Expected<DdsSession> openDdsSession(const DdsOptions& options, const std::string& who) {
  int domain = options.domain;
  if (domain < 0) {
    if (const char* env = std::getenv("DIVNAV_DDS_DOMAIN"); env != nullptr) domain = std::atoi(env);
  }
  std::string config_path = options.config_path;
  if (config_path.empty()) {
    if (const char* env = std::getenv("DIVNAV_DDS_CONFIG"); env != nullptr) config_path = env;
  }
  const dds_domainid_t id = domain < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(domain);
  DdsSession session;
  session.domain_id = domain;
  if (!config_path.empty()) {
    if (domain < 0) return bad("dds: a config file needs an explicit domain id");
    std::ifstream in(config_path);
    if (!in) return Status(ErrorCode::kIo, "cannot open Cyclone config '" + config_path + "'");
    std::stringstream text;
    text << in.rdbuf();
    auto d = dds::Domain::create(id, text.str());
    if (!d) return d.status();
    session.domain = std::move(*d);
  }
  auto p = dds::Participant::create(id);
  if (!p) return p.status();
  session.participant = std::move(*p);
  spdlog::info("[{}] DDS domain {}{}", who,
               domain < 0 ? std::string("default") : std::to_string(domain),
               config_path.empty() ? "" : " (" + config_path + ")");
  return session;
}

const char* divnavVersion() noexcept { return DIVNAV_VERSION; }

std::uint64_t configDigest(const YAML::Node& config) {
  // The Cyclone config file is per host by design (generated from the layout's network map).
  YAML::Node copy = YAML::Clone(config);
  if (copy.IsMap() && copy["dds"] && copy["dds"].IsMap() && copy["dds"]["config"]) {
    copy["dds"].remove("config");
  }
  YAML::Emitter e;
  e << copy;
  return fnv1a64(e.c_str(), e.size());
}

Expected<std::unique_ptr<ProcessHost>> ProcessHost::create(const YAML::Node& config,
                                                           const graph::StageRegistry& registry) {
  if (!config || !config.IsMap()) return bad("process config must be a YAML map");
  std::unique_ptr<ProcessHost> h(new ProcessHost());
  graph::ConfigFields f(config, "process");
  if (Status s = f.get("name", h->name_); !s) return s;
  if (Status s = f.get("host", h->host_); !s) return s;
  double clock_offset_ms = 0.0;  // TEST ONLY: this process's health reports a clock this far off
  if (Status s = f.get("test_clock_offset_ms", clock_offset_ms); !s) return s;
  if (!(std::abs(clock_offset_ms) <= 86'400'000.0)) {
    return bad("process: test_clock_offset_ms must be within a day");
  }
  h->test_clock_offset_ns_ = static_cast<std::int64_t>(clock_offset_ms * 1e6);
  h->config_digest_ = configDigest(config);
  double health_ms = 500.0;
  if (Status s = f.get("health_period_ms", health_ms); !s) return s;
  if (!(health_ms >= 10.0)) return bad("process: health_period_ms must be >= 10");
  h->health_period_ns_ = static_cast<std::int64_t>(health_ms * 1e6);
  auto dds = f.child("dds");
  if (!dds) return dds.status();
  auto dds_options = parseDdsOptions(*dds, "process dds");
  if (!dds_options) return dds_options.status();
  h->dds_ = *dds_options;
  auto rt = f.child("rt");
  if (!rt) return rt.status();
  auto rt_options = parseRealtimeOptions(*rt, "process rt");
  if (!rt_options) return rt_options.status();
  h->rt_ = *rt_options;
  auto br = f.child("bridge");
  if (!br) return br.status();
  {
    graph::ConfigFields b(*br, "process bridge");
    int depth = h->bridge_options_.durable_depth;
    int chunk = static_cast<int>(h->bridge_options_.chunk_cells);
    int blocking = static_cast<int>(h->bridge_options_.max_blocking_ms);
    for (Status s :
         {b.get("durable_depth", depth), b.get("chunk_cells", chunk),
          b.get("max_blocking_ms", blocking),
          b.get("shared_memory_qos", h->bridge_options_.shared_memory_qos),
          b.get("shared_memory_sensors_only", h->bridge_options_.shared_memory_sensors_only),
          b.get("send_thread_per_topic", h->bridge_options_.send_thread_per_topic)}) {
      if (!s) return s;
    }
    auto tf = b.child("test_send_fault");
    if (!tf) return tf.status();
    if (Status s = b.finish(); !s) return s;
    {
      // TEST ONLY: the bridge's fault shim (bridge.hpp, BridgeOptions::test_send_fault).
      graph::ConfigFields t(*tf, "process bridge test_send_fault");
      auto& fault = h->bridge_options_.test_send_fault;
      int delay = 0, every = 0;
      for (Status s :
           {t.get("topic", fault.topic), t.get("delay_ms", delay), t.get("reorder_every", every)}) {
        if (!s) return s;
      }
      if (Status s = t.finish(); !s) return s;
      if (delay < 0 || delay > 60'000 || every < 0 || every == 1) {
        return bad("process bridge test_send_fault: delay_ms 0..60000, reorder_every 0 or >= 2");
      }
      if (!fault.topic.empty() && delay == 0 && every == 0) {
        return bad(
            "process bridge test_send_fault: a topic with neither delay_ms nor "
            "reorder_every");
      }
      fault.delay_ms = delay;
      fault.reorder_every = every;
    }
    if (depth <= 0 || chunk <= 0 || chunk > 1024 || blocking < 0) {
      return bad("process bridge: durable_depth > 0, chunk_cells 1..1024, max_blocking_ms >= 0");
    }
    h->bridge_options_.durable_depth = depth;
    h->bridge_options_.chunk_cells = static_cast<std::uint32_t>(chunk);
    h->bridge_options_.max_blocking_ms = blocking;
  }
  // `stages` is read by hand below.
  (void)f.child("stages");
  if (Status s = f.finish(); !s) return s;
  const YAML::Node stages = config["stages"];
  if (!stages || !stages.IsSequence() || stages.size() == 0) {
    return bad("process '" + h->name_ + "': 'stages' must be a non-empty list");
  }
  for (const YAML::Node& sc : stages) {
    if (!sc.IsMap() || !sc["type"]) {
      return bad("process '" + h->name_ + "': every stage needs a 'type'");
    }
    std::string type;
    try {
      type = sc["type"].as<std::string>();
    } catch (const YAML::Exception&) {
      return bad("process '" + h->name_ + "': stage 'type' must be a string");
    }
    auto stage = registry.create(type, sc);
    if (!stage) return stage.status();
    h->stages_.push_back(std::move(*stage));
  }
  return h;
}

ProcessHost::~ProcessHost() { stop(); }

Status ProcessHost::start() {
  if (started_) return bad("process already started");
  if (dds_.enabled) {
    // The host this process's stamps are marked with when they first go over DDS: the layout's
    // host name, else the machine's (runtime/host_clock.hpp).
    std::string host = host_;
    if (host.empty()) {
      char name[256] = {};
      if (::gethostname(name, sizeof(name) - 1) == 0) host = name;
    }
    runtime::setLocalHost(host);
  }
  // Before any thread exists (DDS's and the stages'), so all of them inherit the settings.
  if (rt_.any()) {
    const RealtimeReport r = applyRealtime(rt_);
    for (const std::string& line : r.lines) {
      if (line.find("not permitted") != std::string::npos) {
        spdlog::warn("[{}] real-time setting {}", name_, line);
      } else {
        spdlog::info("[{}] real-time setting {}", name_, line);
      }
    }
  }
  for (auto& s : stages_) {
    if (Status st = dataflow::connectStage(*s, bus_); !st) {
      return Status(st.code(), "stage '" + s->name() + "': " + st.message());
    }
  }
  if (dds_.enabled) {
    auto session = openDdsSession(dds_, name_);
    if (!session) return session.status();
    dds_session_ = std::move(*session);
    const dds::Participant& participant = dds_session_.participant;
    auto b = bridge::BridgeSet::attach(bus_, participant, bridge_options_, &bridge_health_);
    if (!b) return b.status();
    bridges_ = std::move(*b);
    // Stages that read or write DDS themselves (the ROS 2 ingest) get the participant.
    for (auto& s : stages_) {
      if (auto* user = dynamic_cast<dds::ParticipantUser*>(s.get()); user != nullptr) {
        if (Status st = user->useParticipant(participant); !st) {
          return Status(st.code(), "stage '" + s->name() + "': " + st.message());
        }
      }
    }
    const dds::HealthIdentity identity{name_, host_, divnavVersion(), config_digest_,
                                       test_clock_offset_ns_};
    for (auto& s : stages_) {
      auto hp = dds::HealthPublisher::create(participant, s->name(), clock_, identity);
      if (!hp) return hp.status();
      health_.push_back(std::move(*hp));
    }
    auto hp = dds::HealthPublisher::create(participant, name_ + ".bridge", clock_, identity);
    if (!hp) return hp.status();
    health_.push_back(std::move(*hp));
  }
  bus_.freeze();
  for (auto& s : stages_) {
    s->health().setPeriodNs(s->schedule().period_ns);
    if (Status st = s->start(); !st) {
      return Status(st.code(), "stage '" + s->name() + "' start: " + st.message());
    }
  }
  bridge_health_.setPeriodNs(health_period_ns_);
  if (bridges_) {
    if (Status s = bridges_->start(); !s) return s;
  }
  for (auto& s : stages_) threads_.push_back(std::make_unique<dataflow::StageThread>(*s, clock_));
  started_ = true;
  std::string names;
  for (auto& s : stages_) names += (names.empty() ? "" : ", ") + s->name();
  spdlog::info("[{}] running {} stage(s): {}{}", name_, stages_.size(), names,
               dds_.enabled ? "" : " (in-process only)");
  publishHealth(divnav_msg_STAGE_RUNNING);
  return Status::ok();
}

void ProcessHost::publishHealth(divnav_msg_StageState state) {
  if (health_.empty()) return;
  for (std::size_t i = 0; i < stages_.size(); ++i) {
    (void)health_[i].publish(stages_[i]->health().snapshot(), state);
  }
  bridge_health_.recordTick(0);
  (void)health_.back().publish(bridge_health_.snapshot(), state);
}

void ProcessHost::runUntilShutdown() {
  std::int64_t next = clock_.nowNs() + health_period_ns_;
  while (!runtime::shutdownRequested()) {
    if (!clock_.sleepUntilNs(next, &runtime::shutdownFlag())) break;
    next += health_period_ns_;
    publishHealth(divnav_msg_STAGE_RUNNING);
  }
  spdlog::info("[{}] shutdown requested (signal {})", name_, runtime::shutdownSignal());
}

void ProcessHost::stop() {
  if (!started_ || stopped_) return;
  stopped_ = true;
  publishHealth(divnav_msg_STAGE_STOPPING);
  for (auto it = threads_.rbegin(); it != threads_.rend(); ++it) (*it)->stopAndJoin();
  threads_.clear();
  publishHealth(divnav_msg_STAGE_STOPPING);  // the final counters, for the launcher's table
  for (auto& h : health_) (void)h.writer().waitForAcks(200);
  if (bridges_) {
    bridges_->stop(500);
    bridges_->logHopSummaries(name_);
  }
  spdlog::info("[{}] stopped", name_);
}

}  // namespace divnav::host
