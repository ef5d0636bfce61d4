// The recorder and the replayer (stages/record): what the pipeline's writers publish is recorded
// as raw CDR with its IDL type as schema and comes back, sample for sample, when replayed; a
// channel of another type is skipped and a malformed sample is refused, not sent.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "dds_test_support.hpp"
#include "divnav/bridge/bridge.hpp"
#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/instruction_msg.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/dds/topic.hpp"
#include "divnav/dds/writer.hpp"
#include "divnav/graph/stage_registry.hpp"
#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/mcap/mcap_writer.hpp"
#include "divnav/record/recorder.hpp"
#include "divnav/record/replayer.hpp"
#include "divnav/record/ros2_catalog.hpp"
#include "divnav/ros2/ingest_stage.hpp"
#include "divnav/runtime/clock.hpp"
#include "nav_msgs.h"

namespace divnav::record {
namespace {

namespace fs = std::filesystem;
using dds::testing::joinTestDomain;
using dds::testing::waitFor;

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("divnav_record_" + std::to_string(getpid()) + "_" + name);
}

divnav_msg_Action action(std::uint64_t i) {
  divnav_msg_Action a{};
  a.header.source_seq = 100 + i;
  a.header.seq = i + 1;
  a.action_id = 7000 + i;
  a.kind = static_cast<divnav_msg_ActionKind>(i % 3);
  a.linear_mps = 0.25 * static_cast<double>(i);
  a.angular_radps = -0.5 + 0.01 * static_cast<double>(i);
  a.duration_s = 1.0 / (1.0 + static_cast<double>(i));
  return a;
}

void expectSameAction(const divnav_msg_Action& a, const divnav_msg_Action& b) {
  EXPECT_EQ(a.header.source_seq, b.header.source_seq);
  EXPECT_EQ(a.action_id, b.action_id);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.linear_mps, b.linear_mps);
  EXPECT_EQ(a.angular_radps, b.angular_radps);
  EXPECT_EQ(a.duration_s, b.duration_s);
}

struct Endpoints {
  dds::Topic<divnav_msg_Action> action_topic;
  dds::Topic<divnav_msg_Instruction> instruction_topic;
};

TEST(RecordReplay, RecordsWhatIsPublishedAndReplaysItSampleForSample) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  const dds::Participant& p = dom->participant;
  const fs::path file = temp("actions.mcap");
  RecordOptions ro;
  ro.out_path = file.string();
  ro.topics = {"action", "instruction"};
  auto rec = Recorder::start(p, ro);
  ASSERT_TRUE(rec) << rec.status().toString();

  auto at = dds::Topic<divnav_msg_Action>::create(p, "divnav/action");
  auto it = dds::Topic<divnav_msg_Instruction>::create(p, "divnav/instruction");
  ASSERT_TRUE(at && it);
  bridge::BridgeOptions bo;
  {
    // (Gone before the replay's reader joins, and with them their history for late joiners.)
    auto aw = dds::Writer<divnav_msg_Action>::create(
        p, *at, bridge::qosFor(dataflow::TopicKind::kEvent, bo).get());
    auto iw = dds::Writer<divnav_msg_Instruction>::create(
        p, *it, bridge::qosFor(dataflow::TopicKind::kState, bo).get());
    ASSERT_TRUE(aw && iw);
    for (std::uint64_t i = 0; i < 20; ++i) ASSERT_TRUE(aw->write(action(i)));
    divnav_msg_Instruction ins{};
    ins.query_id = 42;
    std::strncpy(ins.text, "find the remote on the table", sizeof ins.text - 1);
    ASSERT_TRUE(iw->write(ins));
    ASSERT_TRUE(waitFor([&] { return (*rec)->count() >= 21; }, 10'000)) << (*rec)->count();
  }
  auto result = (*rec)->stop();
  ASSERT_TRUE(result) << result.status().toString();
  EXPECT_EQ(result->messages.at("action"), 20u);
  EXPECT_EQ(result->messages.at("instruction"), 1u);

  // The file: one channel per topic, the IDL type as schema, CDR samples.
  {
    auto r = mcap::Reader::open(file.string());
    ASSERT_TRUE(r) << r.status().toString();
    mcap::MessageView m;
    int n = 0;
    while (true) {
      auto got = (*r)->next(m);
      ASSERT_TRUE(got) << got.status().toString();
      if (!*got) break;
      ++n;
      ASSERT_GE(m.size, 4u);
      EXPECT_EQ(m.data[0], 0);
      EXPECT_EQ(m.data[1], 1);  // XCDR1 little-endian, as on the wire
    }
    EXPECT_EQ(n, 21);
    bool action_channel = false;
    for (const auto& [id, c] : (*r)->channels()) {
      if (c.topic != "divnav/action") continue;
      action_channel = true;
      EXPECT_EQ(c.message_encoding, "cdr");
      const mcap::Schema& s = (*r)->schemas().at(c.schema_id);
      EXPECT_EQ(s.name, "divnav::msg::Action");
      EXPECT_EQ(s.encoding, "omgidl");
      const std::string idl(s.data.begin(), s.data.end());
      EXPECT_NE(idl.find("struct Action {"), std::string::npos);
    }
    EXPECT_TRUE(action_channel);
  }

  // Replay into a reader of the same topic: the same samples in the same order.
  dds_qos_t* q = dds_create_qos();
  dds_copy_qos(q, bridge::qosFor(dataflow::TopicKind::kEvent, bo).get());
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  auto ar = dds::Reader<divnav_msg_Action>::create(p, *at, q);
  dds_delete_qos(q);
  ASSERT_TRUE(ar);
  ReplayOptions rp;
  rp.in_path = file.string();
  rp.max_speed = true;
  rp.topics = {"action"};
  auto replayed = replay(p, rp);
  ASSERT_TRUE(replayed) << replayed.status().toString();
  EXPECT_EQ(replayed->published.at("action"), 20u);
  EXPECT_EQ(replayed->skipped.count("divnav/instruction"), 1u);  // not asked for
  std::vector<divnav_msg_Action> got;
  ASSERT_TRUE(waitFor(
      [&] {
        dds::Sample<divnav_msg_Action> s;
        dds_sample_info_t info{};
        while (true) {
          auto one = ar->takeNext(s, info);
          if (!one || !*one) break;
          if (info.valid_data) got.push_back(s.get());
        }
        return got.size() >= 20;
      },
      10'000))
      << got.size();
  ASSERT_EQ(got.size(), 20u);
  for (std::uint64_t i = 0; i < 20; ++i) expectSameAction(got[i], action(i));
  fs::remove(file);
}

TEST(RecordReplay, SkipsAChannelOfAnotherTypeAndRefusesMalformedSamples) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  const dds::Participant& p = dom->participant;
  // A file made by hand: a good Action sample (recorded first), garbage on the same channel, and
  // a channel that names the topic with another type.
  const fs::path good_file = temp("good.mcap");
  {
    RecordOptions ro;
    ro.out_path = good_file.string();
    ro.topics = {"action"};
    auto rec = Recorder::start(p, ro);
    ASSERT_TRUE(rec);
    auto at = dds::Topic<divnav_msg_Action>::create(p, "divnav/action");
    bridge::BridgeOptions bo;
    auto aw = dds::Writer<divnav_msg_Action>::create(
        p, *at, bridge::qosFor(dataflow::TopicKind::kEvent, bo).get());
    ASSERT_TRUE(aw->write(action(3)));
    ASSERT_TRUE(waitFor([&] { return (*rec)->count() >= 1; }, 10'000));
    ASSERT_TRUE((*rec)->stop());
  }  // the writer (and its history) gone
  std::vector<std::uint8_t> good;
  {
    auto r = mcap::Reader::open(good_file.string());
    mcap::MessageView m;
    ASSERT_TRUE(r);
    auto first = (*r)->next(m);
    ASSERT_TRUE(first && *first);
    good.assign(m.data, m.data + m.size);
  }
  const fs::path file = temp("mixed.mcap");
  {
    auto w = mcap::Writer::open(file.string(), {});
    ASSERT_TRUE(w);
    const std::string idl = divnavIdlText();
    auto s = (*w)->addSchema("divnav::msg::Action", "omgidl", {idl.begin(), idl.end()});
    auto other = (*w)->addSchema("someone::Else", "omgidl", {'x'});
    auto c = (*w)->addChannel(*s, "divnav/action", "cdr");
    auto c2 = (*w)->addChannel(*other, "divnav/path", "cdr");
    auto c3 = (*w)->addChannel(*s, "rt/not_ours", "cdr");
    const std::uint8_t garbage[] = {0x00, 0x01, 0x00, 0x00, 0x05};
    ASSERT_TRUE((*w)->write(*c, 1, 1000, 1000, garbage, sizeof garbage));
    ASSERT_TRUE((*w)->write(*c, 2, 2000, 2000, good.data(), good.size()));
    ASSERT_TRUE((*w)->write(*c2, 1, 3000, 3000, good.data(), good.size()));
    ASSERT_TRUE((*w)->write(*c3, 1, 3000, 3000, good.data(), good.size()));
    ASSERT_TRUE((*w)->close());
  }
  auto at = dds::Topic<divnav_msg_Action>::create(p, "divnav/action");
  bridge::BridgeOptions bo;
  auto ar = dds::Reader<divnav_msg_Action>::create(
      p, *at, bridge::qosFor(dataflow::TopicKind::kEvent, bo).get());
  ASSERT_TRUE(ar);
  ReplayOptions rp;
  rp.in_path = file.string();
  rp.max_speed = true;
  auto r = replay(p, rp);
  ASSERT_TRUE(r) << r.status().toString();
  EXPECT_EQ(r->rejected, 1u);
  EXPECT_EQ(r->published.at("action"), 1u);
  ASSERT_EQ(r->skipped.count("divnav/path"), 1u);
  EXPECT_NE(r->skipped.at("divnav/path").find("someone::Else"), std::string::npos);
  EXPECT_EQ(r->skipped.count("rt/not_ours"), 1u);
  divnav_msg_Action got{};
  ASSERT_TRUE(waitFor(
      [&] {
        dds::Sample<divnav_msg_Action> s;
        dds_sample_info_t info{};
        auto one = ar->takeNext(s, info);
        if (one && *one && info.valid_data) {
          got = s.get();
          return true;
        }
        return false;
      },
      10'000));
  expectSameAction(got, action(3));
  // A file that is not MCAP: an error, nothing sent.
  ReplayOptions bad = rp;
  bad.in_path = (fs::path(DIVNAV_SOURCE_DIR) / "README.md").string();
  EXPECT_FALSE(replay(p, bad));
  fs::remove(file);
  fs::remove(good_file);
}

nav_msgs_msg_dds__Odometry_ odometry(int i, char* frame, char* child) {
  nav_msgs_msg_dds__Odometry_ o{};
  o.header.stamp.sec = 1700000000 + i;
  o.header.stamp.nanosec = 250000000u * static_cast<std::uint32_t>(i % 4);
  o.header.frame_id = frame;
  o.child_frame_id = child;
  o.pose.pose.position.x = 0.5 * i;
  o.pose.pose.position.y = -1.25;
  o.pose.pose.orientation.w = 1.0;
  o.pose.covariance[35] = 0.01 * i;
  o.twist.twist.linear.x = 0.2;
  return o;
}

/// A ROS 2 robot's topic (nav_msgs/Odometry on rt/odom, best effort as a driver sends it) is
/// recorded as rosbag2 records it (ros2 profile, channel /odom, ros2msg schema, cdr), Foxglove's
/// reader decodes every message from the file's own schema, and replay puts the samples back on
/// rt/odom unchanged.
TEST(RecordReplay, Ros2TopicsAreRecordedAsRosbag2DoesAndFoxgloveDecodesThem) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  const dds::Participant& p = dom->participant;
  const fs::path file = temp("odom.mcap");
  RecordOptions ro;
  ro.out_path = file.string();
  ro.ros2_topics = {"/odom=nav_msgs/Odometry"};  // the short type name works too
  auto rec = Recorder::start(p, ro);
  ASSERT_TRUE(rec) << rec.status().toString();
  char frame[] = "odom", child[] = "base_link";
  {
    const dds_entity_t t = dds_create_topic(p.handle(), &nav_msgs_msg_dds__Odometry__desc,
                                            "rt/odom", nullptr, nullptr);
    ASSERT_GT(t, 0);
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    const dds_entity_t w = dds_create_writer(p.handle(), t, q, nullptr);
    dds_delete_qos(q);
    ASSERT_GT(w, 0);
    ASSERT_TRUE(waitFor(
        [&] {
          dds_publication_matched_status_t st{};
          return dds_get_publication_matched_status(w, &st) >= 0 && st.current_count > 0;
        },
        10'000));
    for (int i = 0; i < 10; ++i) {
      const auto o = odometry(i, frame, child);
      ASSERT_EQ(dds_write(w, &o), 0);
    }
    ASSERT_TRUE(waitFor([&] { return (*rec)->count() >= 10; }, 10'000)) << (*rec)->count();
    dds_delete(t);
  }
  ASSERT_TRUE((*rec)->stop());
  {
    auto r = mcap::Reader::open(file.string());
    ASSERT_TRUE(r);
    EXPECT_EQ((*r)->profile(), "ros2");
    mcap::MessageView m;
    ASSERT_TRUE((*r)->next(m).value());
    const mcap::Channel& c = (*r)->channels().at(m.channel_id);
    EXPECT_EQ(c.topic, "/odom");
    EXPECT_EQ(c.message_encoding, "cdr");
    EXPECT_EQ(c.metadata.count("offered_qos_profiles"), 1u);
    const mcap::Schema& s = (*r)->schemas().at(c.schema_id);
    EXPECT_EQ(s.name, "nav_msgs/msg/Odometry");
    EXPECT_EQ(s.encoding, "ros2msg");
    EXPECT_EQ(std::string(s.data.begin(), s.data.end()),
              findRos2Type("nav_msgs/msg/Odometry")->ros2msg);
  }
  // Foxglove decodes the file with the schema it carries.
  const fs::path node_dir = fs::path(DIVNAV_SOURCE_DIR) / "test" / "node";
  if (access("/usr/bin/node", X_OK) == 0 && fs::exists(node_dir / "node_modules" / "@mcap")) {
    const fs::path out = temp("odom.json");
    const std::string cmd = "cd '" + node_dir.string() + "' && /usr/bin/node mcap_check.js ros2 '" +
                            file.string() + "' '" + out.string() + "' 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(out);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j.at("profile"), "ros2");
    ASSERT_EQ(j.at("messages").size(), 10u);
    for (int i = 0; i < 10; ++i) {
      const auto& v = j.at("messages")[static_cast<std::size_t>(i)].at("value");
      EXPECT_EQ(v.at("header").at("stamp").at("sec").get<int>(), 1700000000 + i);
      EXPECT_EQ(v.at("header").at("frame_id"), "odom");
      EXPECT_EQ(v.at("child_frame_id"), "base_link");
      EXPECT_EQ(v.at("pose").at("pose").at("position").at("x").get<double>(), 0.5 * i);
      EXPECT_EQ(v.at("pose").at("covariance")[35].get<double>(), 0.01 * i);
      EXPECT_EQ(v.at("twist").at("twist").at("linear").at("x").get<double>(), 0.2);
    }
    fs::remove(out);
  } else {
    std::printf("(Foxglove decode skipped: run deploy/setup.sh for Node.js and test/node)\n");
  }
  // Replay onto rt/odom: the same samples.
  const dds_entity_t t =
      dds_create_topic(p.handle(), &nav_msgs_msg_dds__Odometry__desc, "rt/odom", nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t rd = dds_create_reader(p.handle(), t, q, nullptr);
  dds_delete_qos(q);
  ASSERT_GT(rd, 0);
  ReplayOptions rp;
  rp.in_path = file.string();
  rp.max_speed = true;
  auto replayed = replay(p, rp);
  ASSERT_TRUE(replayed) << replayed.status().toString();
  EXPECT_EQ(replayed->published.at("/odom"), 10u);
  std::vector<double> xs;
  ASSERT_TRUE(waitFor(
      [&] {
        void* buf[1] = {nullptr};
        dds_sample_info_t info{};
        while (dds_take(rd, buf, &info, 1, 1) == 1) {
          const auto* o = static_cast<nav_msgs_msg_dds__Odometry_*>(buf[0]);
          if (info.valid_data) {
            xs.push_back(o->pose.pose.position.x);
            EXPECT_STREQ(o->child_frame_id, "base_link");
          }
          dds_return_loan(rd, buf, 1);
          buf[0] = nullptr;
        }
        return xs.size() >= 10;
      },
      10'000));
  ASSERT_EQ(xs.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(xs[static_cast<std::size_t>(i)], 0.5 * i);
  dds_delete(t);
  fs::remove(file);
}

TEST(RecordReplay, AnUnknownRos2TypeIsRefusedNamingTheKnownOnes) {
  auto dom = joinTestDomain();
  ASSERT_TRUE(dom);
  RecordOptions ro;
  ro.out_path = temp("bad.mcap").string();
  ro.ros2_topics = {"/scan=sensor_msgs/msg/LaserScan"};
  auto rec = Recorder::start(dom->participant, ro);
  ASSERT_FALSE(rec);
  EXPECT_NE(rec.status().message().find("nav_msgs/msg/Odometry"), std::string::npos);
  ro.ros2_topics = {"no_type_given"};
  EXPECT_FALSE(Recorder::start(dom->participant, ro));
  fs::remove(ro.out_path);
}

}  // namespace
}  // namespace divnav::record

namespace divnav::record {
namespace {

// An MCAP written by Foxglove's own writer (@mcap/core, test/node/mcap_check.js `write`: 50
// std_msgs/String messages made by hand as ROS 2 CDR, on /chatter and /other) replays through
// `replay` into the pipeline: the ros2_instructions stage on /chatter turns every one of its
// messages into an instruction, in order. Skipped, saying why, without Node.js or the packages.
TEST(RecordReplay, AFoxgloveWrittenRos2FileReplaysIntoTheInstructionStage) {
  const fs::path node_dir = fs::path(DIVNAV_SOURCE_DIR) / "test" / "node";
  if (access("/usr/bin/node", X_OK) != 0 || !fs::exists(node_dir / "node_modules" / "@mcap")) {
    GTEST_SKIP() << "Node.js or test/node's packages missing: run deploy/setup.sh";
  }
  const fs::path file = temp("foxglove_chatter.mcap"), expect = temp("foxglove_chatter.json");
  const std::string cmd = "cd '" + node_dir.string() + "' && /usr/bin/node mcap_check.js write '" +
                          file.string() + "' '" + expect.string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // What Foxglove wrote on /chatter, in order (the CDR string after the 8-byte header).
  std::vector<std::string> want;
  {
    std::ifstream in(expect);
    const nlohmann::json j = nlohmann::json::parse(in);
    int chatter = -1;
    for (const auto& c : j.at("channels")) {
      if (c.at("topic") == "/chatter") chatter = c.at("id").get<int>();
    }
    ASSERT_GE(chatter, 0);
    for (const auto& m : j.at("messages")) {
      if (m.at("channel_id").get<int>() != chatter) continue;
      const std::string hex = m.at("data_hex").get<std::string>();
      std::string text;
      for (std::size_t i = 16; i + 2 <= hex.size(); i += 2) {
        const char c = static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
        if (c == '\0') break;
        text.push_back(c);
      }
      want.push_back(text);
    }
  }
  ASSERT_GT(want.size(), 20u);

  auto dom = joinTestDomain();
  ASSERT_TRUE(dom) << dom.status().toString();
  graph::StageRegistry registry;
  ASSERT_TRUE(ros2::registerRos2Stages(registry));
  auto made = registry.create("ros2_instructions", YAML::Load("{topic: /chatter}"));
  ASSERT_TRUE(made) << made.status().toString();
  dataflow::Bus bus;
  dataflow::Subscription<dataflow::InstructionMsg> out;
  ASSERT_TRUE(dataflow::connectStage(**made, bus));
  ASSERT_TRUE(bus.subscribe(out, dataflow::topics::kInstruction, dataflow::Delivery::kQueue));
  bus.freeze();
  auto* user = dynamic_cast<dds::ParticipantUser*>(made->get());
  ASSERT_NE(user, nullptr);
  ASSERT_TRUE(user->useParticipant(dom->participant));
  ASSERT_TRUE((*made)->start());

  std::atomic<bool> done{false};
  Expected<ReplayResult> result = Status(ErrorCode::kInternal, "not run");
  std::thread replayer([&] {
    ReplayOptions o;
    o.in_path = file.string();
    o.rate = 0.05;  // the recorded 1 ms spacing becomes 20 ms: the stage keeps up
    o.topics = {"/chatter"};
    result = replay(dom->participant, o);
    done = true;
  });
  std::vector<std::string> got;
  std::vector<std::uint64_t> ids;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until && got.size() < want.size()) {
    (*made)->tick({0, runtime::monotonicNowNs(), 0, false});
    while (auto m = out.take()) {
      got.push_back(m->text);
      ids.push_back(m->query_id);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  replayer.join();
  ASSERT_TRUE(result) << result.status().toString();
  EXPECT_EQ(result->published.at("/chatter"), want.size());
  EXPECT_EQ(result->rejected, 0u);
  EXPECT_EQ(result->skipped.count("/other"), 1u);  // not asked for
  EXPECT_EQ(got, want);
  for (std::size_t i = 1; i < ids.size(); ++i) EXPECT_EQ(ids[i], ids[i - 1] + 1);
  fs::remove(file);
  fs::remove(expect);
}

}  // namespace
}  // namespace divnav::record
