// divnav's MCAP writer and reader against Foxglove's implementation (test/node/mcap_check.js).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "divnav/mcap/mcap_reader.hpp"
#include "divnav/mcap/mcap_writer.hpp"

namespace divnav::mcap {
namespace {

namespace fs = std::filesystem;

const fs::path kNodeDir = fs::path(DIVNAV_SOURCE_DIR) / "test" / "node";

/// Why the interop check cannot run here ("" if it can).
std::string skipReason() {
  if (access("/usr/bin/node", X_OK) != 0) return "Node.js is not installed (deploy/setup.sh)";
  if (!fs::exists(kNodeDir / "node_modules" / "@mcap" / "core")) {
    return "the npm packages are not installed: run deploy/setup.sh (npm ci in test/node)";
  }
  return "";
}

/// Runs `node mcap_check.js args`; its exit code, output in `out`.
int node(const std::string& args, std::string* out) {
  const std::string cmd =
      "cd '" + kNodeDir.string() + "' && /usr/bin/node mcap_check.js " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  std::string text;
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  const int rc = pclose(p);
  if (out) *out = text;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string hex(const std::uint8_t* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("divnav_mcap_interop_" + std::to_string(getpid()) + "_" + name);
}

class WrittenByDivnav : public ::testing::TestWithParam<Compression> {};

TEST_P(WrittenByDivnav, FoxglovesReaderReadsItIndexedAndStreamed) {
  if (const std::string why = skipReason(); !why.empty()) GTEST_SKIP() << why;
  const std::string name = GetParam() == Compression::kNone ? "none" : compressionName(GetParam());
  const fs::path file = temp(name + ".mcap");
  const fs::path expect = temp(name + ".json");
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 32 * 1024;  // several chunks
  o.profile = "ros2";
  auto w = Writer::open(file.string(), o);
  ASSERT_TRUE(w) << w.status().toString();
  nlohmann::json want;
  want["profile"] = "ros2";
  const std::string idl = "module divnav { module msg { struct Thing { long x; }; }; };\n";
  const std::vector<std::uint8_t> idl_bytes(idl.begin(), idl.end());
  auto s1 = (*w)->addSchema("divnav::msg::Thing", "omgidl", idl_bytes);
  const std::vector<std::uint8_t> msg_def = {'i', 'n', 't', '3', '2', ' ', 'x', '\n'};
  auto s2 = (*w)->addSchema("std_msgs/msg/Int32", "ros2msg", msg_def);
  ASSERT_TRUE(s1 && s2);
  want["schemas"] = {{{"id", *s1},
                      {"name", "divnav::msg::Thing"},
                      {"encoding", "omgidl"},
                      {"data_hex", hex(idl_bytes.data(), idl_bytes.size())}},
                     {{"id", *s2},
                      {"name", "std_msgs/msg/Int32"},
                      {"encoding", "ros2msg"},
                      {"data_hex", hex(msg_def.data(), msg_def.size())}}};
  auto c0 = (*w)->addChannel(*s1, "divnav/thing", "cdr", {{"qos", "reliable"}});
  auto c1 = (*w)->addChannel(*s2, "rt/count", "cdr", {{"offered_qos_profiles", ""}});
  ASSERT_TRUE(c0 && c1);
  want["channels"] = {{{"id", *c0},
                       {"schema_id", *s1},
                       {"topic", "divnav/thing"},
                       {"message_encoding", "cdr"},
                       {"metadata", {{"qos", "reliable"}}}},
                      {{"id", *c1},
                       {"schema_id", *s2},
                       {"topic", "rt/count"},
                       {"message_encoding", "cdr"},
                       {"metadata", {{"offered_qos_profiles", ""}}}}};
  want["messages"] = nlohmann::json::array();
  std::mt19937 rng(3);
  for (std::uint32_t i = 0; i < 80; ++i) {
    std::vector<std::uint8_t> data(8 + (i * 997) % 9000);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng() & 0xff);
    data[0] = 0;
    data[1] = 1;  // CDR little-endian encapsulation, as a sample would start
    const std::uint16_t ch = i % 4 == 0 ? *c1 : *c0;
    const std::uint64_t log = 1'750'000'000'000'000'000ull + i * 2'000'000ull;
    const std::uint64_t pub = log - 1000 - i;
    ASSERT_TRUE((*w)->write(ch, i, log, pub, data.data(), data.size()));
    want["messages"].push_back({{"channel_id", ch},
                                {"sequence", i},
                                {"log_time", std::to_string(log)},
                                {"publish_time", std::to_string(pub)},
                                {"data_hex", hex(data.data(), data.size())}});
  }
  ASSERT_TRUE((*w)->close());
  EXPECT_GT((*w)->statistics().chunk_count, 3u);
  std::ofstream(expect) << want.dump();
  std::string out;
  EXPECT_EQ(node("read '" + file.string() + "' '" + expect.string() + "'", &out), 0) << out;
  std::printf("%s", out.c_str());
  // The check can fail: one byte of one message different, and Foxglove's reader says so.
  // (Its second byte is the encapsulation's 0x01: "ff" there is a change.)
  auto& changed = want["messages"][5]["data_hex"];
  changed = changed.get<std::string>().substr(0, 2) + "ff" + changed.get<std::string>().substr(4);
  std::ofstream(expect) << want.dump();
  EXPECT_NE(node("read '" + file.string() + "' '" + expect.string() + "'", &out), 0) << out;
  fs::remove(file);
  fs::remove(expect);
}

INSTANTIATE_TEST_SUITE_P(Compressions, WrittenByDivnav,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& p) {
                           return std::string(
                               p.param == Compression::kNone ? "none" : compressionName(p.param));
                         });

TEST(WrittenByFoxglove, DivnavsReaderReadsEveryRecord) {
  if (const std::string why = skipReason(); !why.empty()) GTEST_SKIP() << why;
  const fs::path file = temp("foxglove.mcap");
  const fs::path expect = temp("foxglove.json");
  std::string out;
  ASSERT_EQ(node("write '" + file.string() + "' '" + expect.string() + "'", &out), 0) << out;
  std::ifstream in(expect);
  const nlohmann::json want = nlohmann::json::parse(in);
  auto r = Reader::open(file.string());
  ASSERT_TRUE(r) << r.status().toString();
  EXPECT_EQ((*r)->profile(), want.at("profile"));
  MessageView m;
  std::size_t i = 0;
  for (;;) {
    auto got = (*r)->next(m);
    ASSERT_TRUE(got) << got.status().toString();
    if (!*got) break;
    ASSERT_LT(i, want.at("messages").size());
    const auto& e = want.at("messages")[i];
    EXPECT_EQ(m.channel_id, e.at("channel_id").get<int>()) << i;
    EXPECT_EQ(m.sequence, e.at("sequence").get<std::uint32_t>()) << i;
    EXPECT_EQ(std::to_string(m.log_time), e.at("log_time").get<std::string>()) << i;
    EXPECT_EQ(std::to_string(m.publish_time), e.at("publish_time").get<std::string>()) << i;
    EXPECT_EQ(hex(m.data, m.size), e.at("data_hex").get<std::string>()) << i;
    ++i;
  }
  EXPECT_EQ(i, want.at("messages").size());
  ASSERT_EQ((*r)->channels().size(), want.at("channels").size());
  for (const auto& c : want.at("channels")) {
    const Channel& got = (*r)->channels().at(c.at("id").get<std::uint16_t>());
    EXPECT_EQ(got.topic, c.at("topic").get<std::string>());
    EXPECT_EQ(got.message_encoding, "cdr");
    EXPECT_EQ(got.metadata.size(), c.at("metadata").size());
  }
  const auto& s = want.at("schemas")[0];
  const Schema& schema = (*r)->schemas().at(s.at("id").get<std::uint16_t>());
  EXPECT_EQ(schema.name, "std_msgs/msg/String");
  EXPECT_EQ(hex(schema.data.data(), schema.data.size()), s.at("data_hex").get<std::string>());
  ASSERT_TRUE((*r)->statistics().has_value());
  EXPECT_EQ((*r)->statistics()->message_count, want.at("messages").size());
  fs::remove(file);
  fs::remove(expect);
}

}  // namespace
}  // namespace divnav::mcap
