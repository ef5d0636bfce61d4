// The process config's bridge map, including the test-only send fault shim, and a layout
// process's own bridge keys (stages/host): checked before anything runs.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "divnav/graph/stage_registry.hpp"
#include "divnav/host/launcher.hpp"
#include "divnav/host/process_host.hpp"

namespace divnav::host {
namespace {

Status createWithBridge(const std::string& bridge) {
  graph::StageRegistry registry;
  EXPECT_TRUE(graph::registerCoreStages(registry).isOk());
  const YAML::Node cfg = YAML::Load("{name: p, dds: {enabled: false}, bridge: " + bridge +
                                    ", stages: [{type: select}]}");
  return ProcessHost::create(cfg, registry).status();
}

TEST(ProcessHostConfig, TheTestSendFaultIsCheckedLikeAnyOtherKey) {
  EXPECT_TRUE(createWithBridge("{durable_depth: 8}").isOk());
  EXPECT_TRUE(
      createWithBridge("{test_send_fault: {topic: cell_measurements, delay_ms: 500}}").isOk());
  EXPECT_TRUE(createWithBridge("{test_send_fault: {topic: pose, reorder_every: 3}}").isOk());
  for (const char* bad :
       {"{test_send_fault: {topic: pose, reorder_every: 1}}",
        "{test_send_fault: {topic: pose, delay_ms: -5}}",
        "{test_send_fault: {topic: pose, delay_ms: 600000}}", "{test_send_fault: {topic: pose}}",
        "{test_send_fault: {topic: pose, delay: 5}}",
        "{test_send_fault: {topic: pose, delay_ms: soon}}"}) {
    SCOPED_TRACE(bad);
    const Status s = createWithBridge(bad);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.toString();
    EXPECT_NE(s.message().find("test_send_fault"), std::string::npos) << s.toString();
  }
}

TEST(LayoutConfig, AProcessesOwnBridgeKeysOverrideTheLayouts) {
  auto layout = parseLayout(YAML::Load(
      "{bridge: {durable_depth: 8, max_blocking_ms: 100}, processes: ["
      "{name: a, stages: [{type: select}]},"
      "{name: b, bridge: {max_blocking_ms: 5, test_send_fault: {topic: pose, delay_ms: 9}},"
      " stages: [{type: select}]}]}"));
  ASSERT_TRUE(layout.hasValue()) << layout.status().toString();
  ASSERT_EQ(layout->processes.size(), 2u);
  const YAML::Node a = layout->processes[0].config["bridge"];
  const YAML::Node b = layout->processes[1].config["bridge"];
  EXPECT_EQ(a["max_blocking_ms"].as<int>(), 100);
  EXPECT_FALSE(a["test_send_fault"]);
  EXPECT_EQ(b["durable_depth"].as<int>(), 8);
  EXPECT_EQ(b["max_blocking_ms"].as<int>(), 5);
  EXPECT_EQ(b["test_send_fault"]["delay_ms"].as<int>(), 9);
  EXPECT_FALSE(parseLayout(YAML::Load("{processes: [{name: a, bridge: 3, stages: []}]}")));
}

TEST(ProcessHostConfig, TheConfigDigestSurvivesTheLaunchersFileAndSeesAChange) {
  auto layout = parseLayout(YAML::Load(
      "{processes: [{name: a, host: robot, stages: [{type: select, period_ms: 625}]}]}"));
  ASSERT_TRUE(layout.hasValue()) << layout.status().toString();
  const YAML::Node& written = layout->processes[0].config;
  EXPECT_EQ(written["host"].as<std::string>(), "robot");
  // The launcher writes the config to a file; the process reads it back.
  YAML::Emitter e;
  e << written;
  const YAML::Node read = YAML::Load(e.c_str());
  EXPECT_EQ(configDigest(read), configDigest(written));
  YAML::Node changed = YAML::Clone(read);
  changed["stages"][0]["period_ms"] = 626;
  EXPECT_NE(configDigest(changed), configDigest(written));
  EXPECT_NE(std::string(divnavVersion()).find('+'), std::string::npos) << divnavVersion();
}

}  // namespace
}  // namespace divnav::host
