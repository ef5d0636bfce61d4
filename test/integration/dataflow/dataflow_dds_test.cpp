// The five core stages over Cyclone DDS, as `divnav process` child processes on loopback (each test
// run isolated by its own domain id and discovery tag): a known sequence of observations, patch
// embeddings and a query set produces the same S_comb as the in-process library computation,
// bitwise, in a one-process and a multi-process layout; a SIGKILLed and restarted update process
// reproduces the no-fault map; a late query process catches up from the durable tiles; malformed
// samples are rejected and counted while the stages keep running.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "divnav/bridge/bridge.hpp"
#include "divnav/bridge/codecs.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/health_monitor.hpp"
#include "divnav/dds/msg_types.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/sequence.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/map/map_checkpoint.hpp"
#include "divnav/query/similarity_engine.hpp"
#include "divnav/runtime/clock.hpp"
#include "graph_sequence.hpp"
#include "synthetic_frames.hpp"

extern char** environ;

namespace divnav {
namespace {

using namespace dataflow;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr int kDim = testing::kSequenceDim;
constexpr int kFrames = 8;
constexpr int kQueries = 3;

// ---- the input sequence and the library result --------------------------------------------------

testing::SyntheticFrame frame(int k) { return testing::sequenceFrame(k); }
std::vector<float> queryEmbeddings(int count) { return testing::sequenceQueries(count); }
/// What the stages must reproduce (test/support/graph_sequence.hpp).
std::vector<float> referenceCombined(int frames) {
  return testing::sequenceCombined(frames, kQueries);
}

template <typename T>
T& must(Loan<T>& l) {
  if (!l) throw std::runtime_error("pool exhausted");
  return *l;
}

// ---- one isolated DDS run: domain, tag, child processes -------------------------------------

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Child {
  pid_t pid = -1;
  std::string name;
  std::string config;
  std::string log;
};

class DdsRun {
 public:
  DdsRun() {
    std::random_device rd;
    tag_ = "divnav-df-" + std::to_string(getpid()) + "-" + std::to_string(rd());
    domain_id_ = 1 + static_cast<int>((getpid() + rd()) % 200);
    setenv("DIVNAV_DDS_TAG", tag_.c_str(), 1);
    dir_ = fs::temp_directory_path() / tag_;
    fs::create_directories(dir_);
    cyclone_ = std::string(DIVNAV_SOURCE_DIR) + "/deploy/cyclone/loopback.xml";
    auto d = dds::Domain::create(domain_id_, readFile(cyclone_));
    if (!d) throw std::runtime_error(d.status().toString());
    domain_ = std::move(*d);
    auto p = dds::Participant::create(domain_id_);
    if (!p) throw std::runtime_error(p.status().toString());
    participant_ = std::move(*p);
  }
  ~DdsRun() {
    for (auto& [name, c] : children_) stopChild(c, SIGKILL);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  const dds::Participant& participant() const { return participant_; }
  int domainId() const { return domain_id_; }
  const fs::path& dir() const { return dir_; }

  /// Writes a process config with these stages and starts `divnav process` on it.
  void startProcess(const std::string& name, const std::vector<std::string>& stage_yaml) {
    const std::string cfg = (dir_ / (name + ".yaml")).string();
    std::ofstream out(cfg);
    out << "name: " << name << "\n"
        << "dds: {domain: " << domain_id_ << ", config: " << cyclone_ << "}\n"
        << "health_period_ms: 100\n"
        << "stages:\n";
    for (const auto& s : stage_yaml) out << "  - " << s << "\n";
    out.close();
    Child c{-1, name, cfg, (dir_ / (name + ".log")).string()};
    spawn(c);
    children_[name] = c;
  }
  void restart(const std::string& name) { spawn(children_.at(name)); }
  void kill(const std::string& name, int sig) { stopChild(children_.at(name), sig); }
  /// Sends `sig` without waiting for anything (SIGSTOP / SIGCONT).
  void signal(const std::string& name, int sig) { ::kill(children_.at(name).pid, sig); }
  /// SIGTERM every child and wait; returns false if one did not exit with 0.
  bool stopAll() {
    bool ok = true;
    for (auto& [name, c] : children_) ok = stopChild(c, SIGTERM) && ok;
    return ok;
  }
  std::string logs() const {
    std::string out;
    for (const auto& [name, c] : children_) out += "---- " + name + "\n" + readFile(c.log);
    return out;
  }

 private:
  void spawn(Child& c) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, c.log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::string exe = DIVNAV_CLI;
    std::vector<std::string> args = {exe, "process", "--config", c.config};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("posix_spawn " + exe + " failed");
    c.pid = pid;
  }
  bool stopChild(Child& c, int sig) {
    if (c.pid <= 0) return true;
    ::kill(c.pid, sig);
    int status = 0;
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    pid_t r = 0;
    while ((r = waitpid(c.pid, &status, WNOHANG)) == 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (r == 0) {
      ::kill(c.pid, SIGKILL);
      waitpid(c.pid, &status, 0);
    }
    c.pid = -1;
    return r > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }

  std::string tag_;
  int domain_id_ = 0;
  fs::path dir_;
  std::string cyclone_;
  dds::Domain domain_;
  dds::Participant participant_;
  std::map<std::string, Child> children_;
};

// Stage configs of the tests: small map, 50 ms periods.
const std::string kMap = "map: {preset: sim, size_x: 128, size_y: 128, feature_dim: 16}";
std::string integrateCfg() { return "{type: integrate, period_ms: 50, " + kMap + "}"; }
std::string updateCfg(const fs::path& dir) {
  return "{type: update, period_ms: 50, phase_ms: 10, checkpoint_every: 1, "
         "checkpoint_path: " +
         (dir / "map.ckpt").string() + ", " + kMap + "}";
}
/// `combine`: the query stage blends S_comb itself (the product graph); false: a blend process
/// does (the five stages of the design, each its own process).
std::string queryCfg(bool combine = true) {
  return std::string("{type: query, period_ms: 50, phase_ms: 20, full_refresh_ticks: 8, ") +
         (combine ? "" : "combine: false, ") + kMap + "}";
}
std::string blendCfg() { return "{type: blend, period_ms: 50, phase_ms: 30}"; }
std::string selectCfg() { return "{type: select, period_ms: 50, phase_ms: 40, " + kMap + "}"; }

/// The newest StageHealth of a stage, polled on every call.
struct Health {
  dds::HealthMonitor monitor;
  divnav_msg_StageHealth get(const std::string& stage) {
    monitor.poll();
    return monitor.latest(stage);
  }
};

bool waitUntil(const std::function<bool()>& pred, int timeout_ms) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!pred()) {
    if (Clock::now() >= deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

/// The test's own process on the bus: publishes the inputs, reads S_comb, all over the bridges.
class Feeder {
 public:
  explicit Feeder(const dds::Participant& p) {
    obs_ = *bus_.advertise<ObservationMsg>(topics::kObservation.name, topics::kObservation.kind,
                                           "test");
    patches_ = *bus_.advertise<PatchEmbeddingsMsg>(topics::kPatchEmbeddings.name,
                                                   topics::kPatchEmbeddings.kind, "test");
    qset_ = *bus_.advertise<QuerySetMsg>(topics::kQuerySet.name, topics::kQuerySet.kind, "test");
    combined_ = *bus_.subscribe<MapWindowMsg>(topics::kCombined.name, topics::kCombined.kind,
                                              Delivery::kQueue);
    auto b = bridge::BridgeSet::attach(bus_, p, bridge::BridgeOptions{}, nullptr);
    if (!b) throw std::runtime_error(b.status().toString());
    bridges_ = std::move(*b);
    bus_.freeze();
    if (Status s = bridges_->start(); !s) throw std::runtime_error(s.toString());
  }
  ~Feeder() { bridges_->stop(200); }

  std::uint32_t matched(const char* topic) const { return bridges_->find(topic)->matched(); }

  void publishQuery() {
    Loan<QuerySetMsg> q = qset_.loan();
    QuerySetMsg& m = must(q);
    m.query_id = 1;
    m.instruction = "find the thing";
    m.texts.assign(kQueries, "thing");
    m.embedding_dim = kDim;
    m.embeddings = queryEmbeddings(kQueries);
    m.decomposition.instruction = m.instruction;
    m.decomposition.primary = "thing";
    m.decomposition.query_set = m.texts;
    qset_.publish(std::move(q));
  }
  /// Frame k of the sequence, as source frame `seq` (0: k + 1).
  void publishFrame(int k, std::uint64_t seq = 0) {
    const auto f = frame(k);
    if (seq == 0) seq = static_cast<std::uint64_t>(k) + 1;
    Loan<ObservationMsg> o = obs_.loan();
    ObservationMsg& om = must(o);
    om.header.source_seq = seq;
    om.header.source_stamp_ns = runtime::monotonicNowNs();
    om.width_px = f.input.depth.width_px;
    om.height_px = f.input.depth.height_px;
    om.depth_m = f.depth_m;
    om.rgb.assign(static_cast<std::size_t>(om.width_px) * om.height_px * 3, 128);
    om.intrinsics = f.input.intrinsics;
    om.T_W_C = f.input.T_W_C;
    obs_.publish(std::move(o));
    Loan<PatchEmbeddingsMsg> p = patches_.loan();
    PatchEmbeddingsMsg& pm = must(p);
    pm.header = om.header;
    pm.rows = f.input.patches.grid_rows;
    pm.cols = f.input.patches.grid_cols;
    pm.dim = f.input.patches.dim;
    pm.data = f.patches;
    patches_.publish(std::move(p));
  }
  /// Applies every S_comb window received so far; returns the newest source_seq seen.
  std::uint64_t drain() {
    while (auto m = combined_.take()) {
      if (m->full || dense_.size() == static_cast<std::size_t>(m->grid_size_x) * m->grid_size_y) {
        dense_.resize(static_cast<std::size_t>(m->grid_size_x) * m->grid_size_y, 0.0f);
        applyWindow(*m, dense_);
        complete_ = complete_ || m->full;
      }
      last_seq_ = std::max(last_seq_, m->header.source_seq);
    }
    return last_seq_;
  }
  /// S_comb as far as received (empty before the first full window).
  const std::vector<float>& combined() {
    drain();
    static const std::vector<float> empty;
    return complete_ ? dense_ : empty;
  }

 private:
  Bus bus_;
  Publisher<ObservationMsg> obs_;
  Publisher<PatchEmbeddingsMsg> patches_;
  Publisher<QuerySetMsg> qset_;
  Subscription<MapWindowMsg> combined_;
  std::unique_ptr<bridge::BridgeSet> bridges_;
  std::vector<float> dense_;
  bool complete_ = false;
  std::uint64_t last_seq_ = 0;
};

/// Sends frame k and waits until S_comb derived from it comes back (re-sending if the first copy
/// found no matched reader; the update stage skips a frame it already fused).
bool sendPaced(Feeder& feeder, int k) {
  const std::uint64_t seq = static_cast<std::uint64_t>(k) + 1;
  for (int attempt = 0; attempt < 5; ++attempt) {
    feeder.publishFrame(k);
    if (waitUntil([&] { return feeder.drain() >= seq; }, 3000)) return true;
  }
  return false;
}

::testing::AssertionResult equalsReference(Feeder& feeder, const std::vector<float>& ref,
                                           int timeout_ms) {
  std::size_t mismatches = 0;
  const bool ok = waitUntil(
      [&] {
        const std::vector<float>& got = feeder.combined();
        if (got.size() != ref.size()) return false;
        mismatches = 0;
        for (std::size_t i = 0; i < ref.size(); ++i) mismatches += got[i] != ref[i];
        return mismatches == 0;
      },
      timeout_ms);
  if (ok) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "S_comb differs from the library result in " << mismatches << " of " << ref.size()
         << " cells (received " << feeder.combined().size() << " cells)";
}

int nonZero(const std::vector<float>& v) {
  int n = 0;
  for (float x : v) n += x != 0.0f;
  return n;
}

bool waitMatched(Feeder& f, int timeout_ms) {
  return waitUntil(
      [&] {
        return f.matched(topics::kObservation.name) > 0 &&
               f.matched(topics::kPatchEmbeddings.name) > 0 &&
               f.matched(topics::kCombined.name) > 0;
      },
      timeout_ms);
}

// ---- tests --------------------------------------------------------------------------------

TEST(DataflowDds, OneProcessLayoutMatchesTheLibraryBitwise) {
  DdsRun run;
  run.startProcess("all-in-one", {integrateCfg(), updateCfg(run.dir()), queryCfg(), selectCfg()});
  Feeder feeder(run.participant());
  ASSERT_TRUE(waitMatched(feeder, 10000)) << run.logs();
  feeder.publishQuery();
  for (int k = 0; k < kFrames; ++k)
    ASSERT_TRUE(sendPaced(feeder, k)) << "frame " << k << run.logs();
  const auto ref = referenceCombined(kFrames);
  ASSERT_GT(nonZero(ref), 100);
  EXPECT_TRUE(equalsReference(feeder, ref, 5000)) << run.logs();
  EXPECT_TRUE(run.stopAll()) << run.logs();
}

TEST(DataflowDds, MultiProcessLayoutMatchesTheLibraryBitwise) {
  DdsRun run;
  run.startProcess("integrate", {integrateCfg()});
  run.startProcess("update", {updateCfg(run.dir())});
  run.startProcess("query", {queryCfg(false)});
  run.startProcess("blend", {blendCfg()});
  run.startProcess("select", {selectCfg()});
  Feeder feeder(run.participant());
  ASSERT_TRUE(waitMatched(feeder, 10000)) << run.logs();
  feeder.publishQuery();
  for (int k = 0; k < kFrames; ++k)
    ASSERT_TRUE(sendPaced(feeder, k)) << "frame " << k << run.logs();
  const auto ref = referenceCombined(kFrames);
  EXPECT_TRUE(equalsReference(feeder, ref, 5000)) << run.logs();
  EXPECT_TRUE(run.stopAll()) << run.logs();
}

TEST(DataflowDds, KilledAndRestartedUpdateProcessReproducesTheNoFaultMap) {
  DdsRun run;
  Health health{std::move(*dds::HealthMonitor::create(run.participant()))};
  run.startProcess("integrate", {integrateCfg()});
  run.startProcess("update", {updateCfg(run.dir())});
  run.startProcess("offboard", {queryCfg()});
  Feeder feeder(run.participant());
  ASSERT_TRUE(waitMatched(feeder, 10000)) << run.logs();
  feeder.publishQuery();
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(sendPaced(feeder, k)) << "frame " << k << run.logs();
  // The checkpoint writer runs off the tick: on a loaded machine it may not have committed one
  // yet, and the restart would then start empty (correct, but not the reload this is about).
  const std::string ckpt = (run.dir() / "map.ckpt").string();
  ASSERT_TRUE(waitUntil([&] { return CheckpointStore::exists(ckpt); }, 10000))
      << "no checkpoint committed" << run.logs();
  run.kill("update", SIGKILL);  // no stop(), no final checkpoint
  // Two frames while the update process is down: integrate still publishes them (durable).
  for (int k = 4; k < 6; ++k) {
    feeder.publishFrame(k);
    ASSERT_TRUE(waitUntil([&] { return health.get("integrate").last_source_seq >= k + 1u; }, 5000))
        << "integrate did not take frame " << k << run.logs();
  }
  run.restart("update");
  ASSERT_TRUE(waitUntil([&] { return feeder.drain() >= 6; }, 10000))
      << "restarted update did not catch up" << run.logs();
  for (int k = 6; k < kFrames; ++k)
    ASSERT_TRUE(sendPaced(feeder, k)) << "frame " << k << run.logs();
  EXPECT_TRUE(equalsReference(feeder, referenceCombined(kFrames), 5000)) << run.logs();
  EXPECT_NE(run.logs().find("reloaded"), std::string::npos) << run.logs();
  EXPECT_TRUE(run.stopAll()) << run.logs();
}

TEST(DataflowDds, LateQueryProcessCatchesUpFromTheDurableTiles) {
  DdsRun run;
  Health health{std::move(*dds::HealthMonitor::create(run.participant()))};
  run.startProcess("robot", {integrateCfg(), updateCfg(run.dir())});
  Feeder feeder(run.participant());
  ASSERT_TRUE(waitUntil([&] { return feeder.matched(topics::kObservation.name) > 0; }, 10000));
  feeder.publishQuery();
  for (int k = 0; k < kFrames; ++k) {
    const std::uint64_t seq = static_cast<std::uint64_t>(k) + 1;
    bool fused = false;
    for (int attempt = 0; attempt < 5 && !fused; ++attempt) {
      feeder.publishFrame(k);
      fused = waitUntil([&] { return health.get("update").last_source_seq >= seq; }, 3000);
    }
    ASSERT_TRUE(fused) << "frame " << k << run.logs();
  }
  EXPECT_TRUE(feeder.combined().empty());   // no query stage yet: no S_comb
  run.startProcess("query", {queryCfg()});  // joins late: tiles and query set are durable
  EXPECT_TRUE(equalsReference(feeder, referenceCombined(kFrames), 15000)) << run.logs();
  EXPECT_TRUE(run.stopAll()) << run.logs();
}

TEST(DataflowDds, MalformedSamplesAreRejectedCountedAndTheStagesKeepRunning) {
  DdsRun run;
  Health health{std::move(*dds::HealthMonitor::create(run.participant()))};
  run.startProcess("integrate", {integrateCfg()});
  run.startProcess("update", {updateCfg(run.dir())});
  const dds::Participant& p = run.participant();
  // Raw writers with the bridges' QoS, so the samples reach the stages' bridges unchanged.
  auto obs_topic = *dds::Topic<divnav_msg_Observation>::create(p, "divnav/observation");
  auto meas_topic = *dds::Topic<divnav_msg_CellMeasurements>::create(p, "divnav/cell_measurements");
  const auto sensor_qos = bridge::qosFor(TopicKind::kSensor, bridge::BridgeOptions{});
  const auto durable_qos = bridge::qosFor(TopicKind::kDurableStream, bridge::BridgeOptions{});
  auto obs_w = *dds::Writer<divnav_msg_Observation>::create(p, obs_topic, sensor_qos.get());
  auto meas_w = *dds::Writer<divnav_msg_CellMeasurements>::create(p, meas_topic, durable_qos.get());
  ASSERT_TRUE(waitUntil(
      [&] {
        return obs_w.publicationMatched()->current_count > 0 &&
               meas_w.publicationMatched()->current_count > 0;
      },
      10000));

  std::vector<float> depth(64 * 48, 2.0f);
  std::vector<std::uint8_t> rgb(64 * 48 * 3, 1);
  dds::Sample<divnav_msg_Observation> o;
  o->width_px = 64;
  o->height_px = 48;
  o->fx_px = o->fy_px = 32;
  o->cx_px = 32;
  o->cy_px = 24;
  for (int i = 0; i < 4; ++i) o->T_W_C[i * 5] = 1.0;
  // Observations are a sensor topic (KEEP_LAST 1): send one bad sample at a time and wait until
  // it was refused, or a newer one would replace it in the reader's cache before it is looked at.
  int refused = 0;
  auto sendBad = [&]() {
    ++refused;
    return obs_w.write(o.get()).isOk() &&
           waitUntil([&] { return health.get("integrate.bridge").rejected >= refused + 0u; }, 5000);
  };
  dds::lend(o->depth_m, depth.data(), depth.size() - 1);  // wrong size
  dds::lend(o->rgb, rgb.data(), rgb.size());
  EXPECT_TRUE(sendBad()) << run.logs();
  dds::lend(o->depth_m, depth.data(), depth.size());
  o->T_W_C[3] = std::nan("");  // NaN pose
  EXPECT_TRUE(sendBad()) << run.logs();
  o->T_W_C[3] = 0.0;
  o->T_W_C[0] = 2.0;  // not rigid
  EXPECT_TRUE(sendBad()) << run.logs();

  std::vector<std::uint32_t> cells = {5, 200000};  // second outside the 128 x 128 grid
  std::vector<float> c = {1.0f, 1.0f}, feat(2 * kDim, 0.1f);
  dds::Sample<divnav_msg_CellMeasurements> m;
  m->header.source_seq = 100;
  m->grid = divnav_msg_GridInfo{128, 128, 0.1, 0.0f, 0.0f};
  m->feature_dim = kDim;
  m->chunk_count = 1;
  dds::lend(m->cell_index, cells.data(), cells.size());
  dds::lend(m->c_new, c.data(), c.size());
  dds::lend(m->o_new, c.data(), c.size());
  dds::lend(m->obstacle_weight, c.data(), c.size());
  dds::lend(m->features, feat.data(), feat.size());
  ASSERT_TRUE(meas_w.write(m.get()));  // out-of-bound cell index
  cells[1] = 6;
  feat[3] = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(meas_w.write(m.get()));  // non-finite feature
  feat[3] = 0.1f;
  dds::lend(m->features, feat.data(), feat.size() - 1);
  ASSERT_TRUE(meas_w.write(m.get()));  // sizes that disagree

  EXPECT_TRUE(waitUntil([&] { return health.get("update.bridge").rejected >= 3; }, 5000))
      << run.logs();
  EXPECT_NE(run.logs().find("rejected sample"), std::string::npos);
  // Still running: ticks go on, and a good frame is fused.
  const auto ticks = health.get("update").ticks;
  EXPECT_TRUE(waitUntil([&] { return health.get("update").ticks > ticks + 2; }, 5000));
  Feeder feeder(run.participant());
  ASSERT_TRUE(waitUntil([&] { return feeder.matched(topics::kObservation.name) > 0; }, 10000));
  bool fused = false;
  for (int attempt = 0; attempt < 5 && !fused; ++attempt) {
    feeder.publishFrame(0);
    fused = waitUntil([&] { return health.get("update").last_source_seq >= 1; }, 3000);
  }
  EXPECT_TRUE(fused) << run.logs();
  EXPECT_EQ(health.get("update").rejected, 0u);  // the bridge refused them before the stage
  EXPECT_TRUE(run.stopAll()) << run.logs();
}

TEST(DataflowDds, AStalledSensorIsNoticedThroughTheDeadline) {
  DdsRun run;
  run.startProcess("integrate", {integrateCfg()});
  const dds::Participant& p = run.participant();
  auto obs_topic = *dds::Topic<divnav_msg_Observation>::create(p, "divnav/observation");
  const auto sensor_qos = bridge::qosFor(TopicKind::kSensor, bridge::BridgeOptions{});
  auto obs_w = *dds::Writer<divnav_msg_Observation>::create(p, obs_topic, sensor_qos.get());
  ASSERT_TRUE(waitUntil([&] { return obs_w.publicationMatched()->current_count > 0; }, 10000));
  const std::string kStalled = "no sample within the deadline";
  dds::Sample<divnav_msg_Observation> o;  // content does not matter: the bridge rejects it
  ASSERT_TRUE(obs_w.write(o.get()));
  // Not before the deadline (2.5 s): the message must come from the missed deadline, not the write.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_EQ(run.logs().find(kStalled), std::string::npos) << run.logs();
  EXPECT_TRUE(waitUntil([&] { return run.logs().find(kStalled) != std::string::npos; }, 8000))
      << run.logs();
  EXPECT_TRUE(run.stopAll()) << run.logs();
}

TEST(DataflowDds, LauncherRestartsACrashedProcessAndStopsAllOnSigint) {
  DdsRun run;  // domain, tag and temp dir; the launcher itself is the child here
  Health health{std::move(*dds::HealthMonitor::create(run.participant()))};
  const fs::path layout = run.dir() / "layout.yaml";
  {
    std::ofstream out(layout);
    out << "name: test\nrestart_limit: 2\nstop_timeout_ms: 5000\n"
        << "dds: {domain: " << run.domainId() << ", config: " << DIVNAV_SOURCE_DIR
        << "/deploy/cyclone/loopback.xml}\nprocesses:\n"
        << "  - {name: robot, stages: [" << integrateCfg() << "]}\n"
        << "  - {name: offboard, stages: [" << blendCfg() << "]}\n";
  }
  const std::string log = (run.dir() / "launch.log").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> args = {DIVNAV_CLI, "launch", layout.string(), "--work-dir",
                                   (run.dir() / "launch").string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t launcher = -1;
  ASSERT_EQ(posix_spawn(&launcher, DIVNAV_CLI, &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  ASSERT_TRUE(waitUntil([&] { return health.get("integrate").ticks > 2; }, 10000)) << readFile(log);
  ASSERT_TRUE(waitUntil([&] { return health.get("blend").ticks > 2; }, 10000)) << readFile(log);
  // The robot process's pid from the launcher's log, then crash it.
  // Plain parsing rather than std::regex: GCC 12's libstdc++ regex trips -Wmaybe-uninitialized
  // at -O1 with the sanitizers (a false positive, fatal under -Werror).
  const std::string text = readFile(log);
  const std::string marker = "started robot (pid ";
  const auto at = text.find(marker);
  ASSERT_NE(at, std::string::npos) << text;
  const pid_t robot = static_cast<pid_t>(std::stol(text.substr(at + marker.size())));
  ASSERT_GT(robot, 0) << text;
  ::kill(robot, SIGKILL);
  ASSERT_TRUE(waitUntil(
      [&] { return readFile(log).find("restarting robot (1 of 2)") != std::string::npos; }, 5000))
      << readFile(log);
  EXPECT_NE(readFile(log).find("[robot] "), std::string::npos);  // child output is prefixed
  const auto ticks = health.get("integrate").ticks;
  EXPECT_TRUE(waitUntil(
      [&] {
        return health.get("integrate").ticks < ticks || health.get("integrate").ticks > ticks + 3;
      },
      10000));  // a new integrate process ticks
  ::kill(launcher, SIGINT);
  int status = 0;
  pid_t r = 0;
  ASSERT_TRUE(
      waitUntil([&] { return (r = waitpid(launcher, &status, WNOHANG)) == launcher; }, 15000))
      << readFile(log);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << readFile(log);
  EXPECT_NE(readFile(log).find("offboard exited with 0"), std::string::npos) << readFile(log);
}

/// Starts `divnav launch LAYOUT --host HOST` with its output in `log`; returns its pid.
pid_t spawnLauncher(const fs::path& layout, const std::string& host, const std::string& log,
                    const fs::path& work) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> args = {DIVNAV_CLI, "launch",     layout.string(), "--host",
                                   host,       "--work-dir", work.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, DIVNAV_CLI, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Issue 15: one layout, each host's part started by its own launcher (`--host`); each reports
// the other's processes from the health topic: up, with the build, a configuration that
// differs from what its own copy of the layout says, and a clock that is off (the skew test).
// Children carry their names.
TEST(DataflowDds, EachHostsLauncherReportsTheOtherHostsProcesses) {
  DdsRun run;
  auto writeLayout = [&](const fs::path& path, int integrate_period_ms) {
    std::ofstream out(path);
    // Each launcher generates its host's Cyclone config from the network map (both "hosts"
    // on lo here).
    out << "name: two-hosts\nrestart_limit: 0\nstop_timeout_ms: 5000\n"
        << "dds: {domain: " << run.domainId() << "}\n"
        << "network: {socket_buffers: best_effort, hosts: {"
        << "robot: {address: 127.0.0.1, interface: lo}, "
        << "offboard: {address: 127.0.0.1, interface: lo}}}\nprocesses:\n"
        // The robot's clock is 3 s ahead (TEST ONLY option): the offboard launcher reports it.
        << "  - {name: robot, host: robot, test_clock_offset_ms: 3000, stages: [{type: "
        << "integrate, period_ms: " << integrate_period_ms << "}]}\n"
        << "  - {name: offboard, host: offboard, stages: [" << blendCfg() << "]}\n";
  };
  const fs::path robot_layout = run.dir() / "robot.yaml";
  const fs::path offboard_layout = run.dir() / "offboard.yaml";
  writeLayout(robot_layout, 625);
  writeLayout(offboard_layout, 500);  // the offboard PC's copy says another period for robot
  const std::string robot_log = (run.dir() / "robot.log").string();
  const std::string offboard_log = (run.dir() / "offboard.log").string();
  const pid_t r = spawnLauncher(robot_layout, "robot", robot_log, run.dir() / "wr");
  const pid_t o = spawnLauncher(offboard_layout, "offboard", offboard_log, run.dir() / "wo");
  ASSERT_GT(r, 0);
  ASSERT_GT(o, 0);
  auto logs = [&] { return readFile(robot_log) + "\n----\n" + readFile(offboard_log); };
  EXPECT_TRUE(waitUntil(
      [&] {
        return readFile(robot_log).find("offboard@offboard is up (version") != std::string::npos;
      },
      20000))
      << logs();
  EXPECT_NE(readFile(robot_log).find("Cyclone config for host 'robot' generated"),
            std::string::npos)
      << logs();
  EXPECT_TRUE(fs::exists(run.dir() / "wr" / "cyclone-robot.xml"));
  EXPECT_TRUE(waitUntil(
      [&] { return readFile(offboard_log).find("robot@robot is up") != std::string::npos; }, 20000))
      << logs();
  EXPECT_NE(readFile(offboard_log).find("robot@robot runs another configuration"),
            std::string::npos)
      << logs();
  EXPECT_EQ(readFile(robot_log).find("runs another configuration"), std::string::npos) << logs();
  EXPECT_TRUE(waitUntil(
      [&] {
        return readFile(offboard_log).find("robot@robot's clock is ") != std::string::npos &&
               readFile(offboard_log).find("ahead of this host's") != std::string::npos;
      },
      20000))
      << logs();
  {
    // 3000 ms less the delivery and poll delay of the fastest sample of a window (< 150 ms).
    const std::string t = readFile(offboard_log);
    const std::string key = "robot@robot's clock is ";
    const auto at = t.find(key);
    ASSERT_NE(at, std::string::npos);
    const double ms = std::stod(t.substr(at + key.size()));
    EXPECT_GT(ms, 2850.0) << t;
    EXPECT_LE(ms, 3000.0) << t;
  }
  EXPECT_EQ(readFile(robot_log).find("'s clock is"), std::string::npos) << logs();
  EXPECT_EQ(readFile(robot_log).find("a different build"), std::string::npos) << logs();
  // Only its own part: the robot launcher never started the offboard process.
  EXPECT_EQ(readFile(robot_log).find("started offboard"), std::string::npos) << logs();
  // The child's name and executable, as ps shows them.
  const std::string text = readFile(robot_log);
  const std::string marker = "started robot (pid ";
  const auto at = text.find(marker);
  ASSERT_NE(at, std::string::npos) << text;
  const std::string pid = std::to_string(std::stol(text.substr(at + marker.size())));
  std::string comm = readFile("/proc/" + pid + "/comm");
  EXPECT_EQ(comm.substr(0, comm.find('\n')), "dv-robot");
  const std::string cmdline = readFile("/proc/" + pid + "/cmdline");
  EXPECT_EQ(cmdline.substr(0, cmdline.find('\0')), fs::canonical(DIVNAV_CLI).string());
  for (pid_t p : {r, o}) {
    ::kill(p, SIGINT);
    int status = 0;
    EXPECT_TRUE(waitUntil([&] { return waitpid(p, &status, WNOHANG) == p; }, 15000)) << logs();
  }
}

TEST(DataflowDds, AStoppedReaderProcessDoesNotSlowTheWritersTick) {
  // The query stage writes a full S_i window (3 x 128 x 128 floats, 196 KB) per frame to a blend
  // process that is stopped (SIGSTOP): its reliable keep-all writer fills the reader's buffers
  // and Cyclone's writer history, and a write then blocks (up to max_blocking_ms = 1000 ms). It
  // blocks on the process's send thread, never in the query stage's tick.
  DdsRun run;
  Health health{std::move(*dds::HealthMonitor::create(run.participant()))};
  const std::string query =
      "{type: query, release: input, period_ms: 50, full_refresh_ticks: 1, combine: false, " +
      kMap + "}";
  run.startProcess("producer",
                   {"{type: integrate, release: input, period_ms: 50, " + kMap + "}",
                    "{type: update, release: input, period_ms: 50, " + kMap + "}", query});
  run.startProcess("blend", {"{type: blend, release: input, period_ms: 50}"});
  Feeder feeder(run.participant());
  ASSERT_TRUE(waitUntil([&] { return feeder.matched(topics::kObservation.name) > 0; }, 10000))
      << run.logs();
  feeder.publishQuery();
  auto frames = [&](int from, int to) {
    for (int k = from; k < to; ++k) {
      feeder.publishFrame(k % kFrames, static_cast<std::uint64_t>(k) + 1);  // new frames, same room
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  frames(0, 40);
  ASSERT_TRUE(waitUntil([&] { return health.get("query").ticks > 20; }, 10000)) << run.logs();
  const divnav_msg_StageHealth before = health.get("query");
  run.signal("blend", SIGSTOP);
  frames(40, 300);  // ~50 MB of windows, far beyond the writer history: the writes block
  const std::uint64_t ticks_before = before.ticks;
  ASSERT_TRUE(waitUntil([&] { return health.get("query").ticks > ticks_before + 100; }, 20000))
      << run.logs();
  const divnav_msg_StageHealth during = health.get("query");
  run.signal("blend", SIGCONT);
  const divnav_msg_StageHealth bridge = health.get("producer.bridge");
  std::printf(
      "query tick p99 %.1f ms before, %.1f ms with the reader stopped (max %.1f ms); "
      "producer bridge dropped %llu\n",
      before.tick_p99_ns * 1e-6, during.tick_p99_ns * 1e-6, during.max_processing_ns * 1e-6,
      static_cast<unsigned long long>(bridge.dropped));
  // Generous bounds for a loaded machine: a tick that waited on a blocked write would take up to
  // the 1000 ms max_blocking_ms.
  EXPECT_LT(during.max_processing_ns, 500'000'000) << run.logs();
  EXPECT_LT(during.tick_p99_ns, before.tick_p99_ns + 100'000'000) << run.logs();
  EXPECT_TRUE(run.stopAll()) << run.logs();
  // The scenario is real: the send thread's writes of the windows did wait for the reader.
  const std::string logs = run.logs();
  const auto at = logs.find("sent divnav/similarity_maps:");
  ASSERT_NE(at, std::string::npos) << logs;
  const std::string line = logs.substr(at, logs.find('\n', at) - at);
  std::printf("%s\n", line.c_str());
  const double max_write_ms = std::stod(line.substr(line.find("max_write_ms=") + 13));
  EXPECT_GT(max_write_ms, 50.0) << line;
}

}  // namespace
}  // namespace divnav
