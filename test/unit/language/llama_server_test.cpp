// The real llama-server test of issue 5 (gated): starts llama.cpp's llama-server on 127.0.0.1 with
// a tiny random-weight GGUF and checks the structured-output path end to end. Skipped unless
// DIVNAV_LLAMA_SERVER (the binary) and DIVNAV_LLAMA_MODEL (the .gguf) are set; run it with
// deploy/llama-server-test.sh. Random weights: only the plumbing is tested (HTTP, the schema the
// server enforces with its grammar, strict parsing), never the quality of an answer.
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "divnav/language/lvlm_decomposer.hpp"
#include "divnav/language/lvlm_validator.hpp"

extern char** environ;

namespace divnav {
namespace {

using nlohmann::json;

const std::string kDataDir = std::string(DIVNAV_SOURCE_DIR) + "/deploy/language";

int freePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    if (fd >= 0) close(fd);
    return -1;
  }
  close(fd);
  return ntohs(addr.sin_port);
}

class LlamaServer : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* server = std::getenv("DIVNAV_LLAMA_SERVER");
    const char* model = std::getenv("DIVNAV_LLAMA_MODEL");
    if (server == nullptr || model == nullptr) return;
    port_ = freePort();
    ASSERT_GT(port_, 0);
    const std::string port = std::to_string(port_);
    // --no-jinja --chat-template chatml: the default Jinja path fails to set up samplers with
    // this model (shared/docs/perception-notes.md section 6).
    std::vector<std::string> args = {
        server,       "-m",   model, "--host", "127.0.0.1",  "--port",          port,
        "-c",         "2048", "-t",  "2",      "--no-jinja", "--chat-template", "chatml",
        "--no-webui", "-np",  "1"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ASSERT_EQ(posix_spawn(&pid_, server, nullptr, nullptr, argv.data(), environ), 0);
    httplib::Client client("127.0.0.1", port_);
    client.set_connection_timeout(1, 0);
    for (int i = 0; i < 600; ++i) {
      auto res = client.Get("/health");
      if (res && res->status == 200) {
        ready_ = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(ready_) << "llama-server did not become healthy within 60 s";
  }
  static void TearDownTestSuite() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
      pid_ = -1;
    }
  }
  void SetUp() override {
    if (std::getenv("DIVNAV_LLAMA_SERVER") == nullptr ||
        std::getenv("DIVNAV_LLAMA_MODEL") == nullptr) {
      GTEST_SKIP() << "set DIVNAV_LLAMA_SERVER and DIVNAV_LLAMA_MODEL "
                      "(deploy/llama-server-test.sh does)";
    }
    ASSERT_TRUE(ready_);
  }
  static LvlmConfig config() {
    LvlmConfig c;
    c.base_url = "http://127.0.0.1:" + std::to_string(port_) + "/v1";
    c.model = "tiny-random";
    c.max_tokens = 400;
    c.http.total_timeout_ms = 60000;
    c.max_attempts = 1;
    return c;
  }

  static inline pid_t pid_ = -1;
  static inline int port_ = -1;
  static inline bool ready_ = false;
};

constexpr ReplyLimits kLimits{2, 16};

/// UTF-8 code points (continuation bytes 10xxxxxx not counted).
std::size_t codePoints(const std::string& s) {
  std::size_t n = 0;
  for (const unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
  return n;
}

TEST_F(LlamaServer, ReplyFollowsTheDecompositionSchema) {
  auto rules = Lexicon::loadFile(kDataDir + "/lexicon.yaml");
  ASSERT_TRUE(rules.hasValue());
  auto prompts = PromptSet::load(kDataDir, "decompose");
  ASSERT_TRUE(prompts.hasValue());
  LvlmDecomposer decomposer(std::make_unique<LvlmClient>(config()),
                            RuleDecomposer(std::move(*rules)), std::move(*prompts), kLimits);
  auto messages = decomposer.buildMessages("find the remote on the table");
  ASSERT_TRUE(messages.hasValue());
  LvlmCallStats stats;
  const auto t0 = std::chrono::steady_clock::now();
  auto content =
      decomposer.client().complete(*messages, "decompose", decomposer.replySchema(), &stats);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // Reported, not asserted (docs/language.md records it).
  std::printf("[llama-server] decompose request latency: %.1f ms\n", ms);
  RecordProperty("decompose_request_ms", std::to_string(ms));
  ASSERT_TRUE(content.hasValue()) << content.status().toString();
  EXPECT_EQ(stats.last_http_status, 200);
  // Whatever the random weights produce, the server's grammar kept it inside the schema.
  const json reply = json::parse(*content, nullptr, false);
  ASSERT_FALSE(reply.is_discarded()) << *content;
  ASSERT_TRUE(reply.is_object()) << *content;
  EXPECT_EQ(reply.size(), 2u) << *content;
  ASSERT_TRUE(reply["primary"].is_string()) << *content;
  // JSON Schema's maxLength counts characters (code points), not bytes: random weights emit
  // non-ASCII text, so 16 characters can be more than 16 bytes (the decomposer's own byte limit
  // then rejects the reply on its length, which the next test accepts as a rejection on meaning).
  EXPECT_LE(codePoints(reply["primary"].get<std::string>()), kLimits.max_text_bytes) << *content;
  ASSERT_TRUE(reply["targets"].is_array()) << *content;
  EXPECT_GE(reply["targets"].size(), 1u);
  EXPECT_LE(reply["targets"].size(), kLimits.max_targets);
  const json& relations =
      decomposer.replySchema()["properties"]["targets"]["items"]["properties"]["relation"]["enum"];
  for (const json& t : reply["targets"]) {
    ASSERT_TRUE(t.is_object());
    EXPECT_EQ(t.size(), 4u) << t.dump();
    EXPECT_TRUE(t["text"].is_string());
    if (t["text"].is_string()) {
      EXPECT_LE(codePoints(t["text"].get<std::string>()), kLimits.max_text_bytes) << t.dump();
    }
    EXPECT_TRUE(t["primary"].is_boolean());
    EXPECT_TRUE(t["kind"] == "explicit" || t["kind"] == "inferred" || t["kind"] == "implied");
    EXPECT_NE(std::find(relations.begin(), relations.end(), t["relation"]), relations.end())
        << t.dump();
  }
}

TEST_F(LlamaServer, DecomposerEitherAcceptsOrRejectsOnMeaningNotOnForm) {
  auto rules = Lexicon::loadFile(kDataDir + "/lexicon.yaml");
  ASSERT_TRUE(rules.hasValue());
  auto prompts = PromptSet::load(kDataDir, "decompose");
  ASSERT_TRUE(prompts.hasValue());
  LvlmDecomposer decomposer(std::make_unique<LvlmClient>(config()),
                            RuleDecomposer(std::move(*rules)), std::move(*prompts), kLimits);
  for (const char* instruction : {"the blue rug in the bathroom", "the room is on fire!"}) {
    const auto t0 = std::chrono::steady_clock::now();
    auto report = decomposer.decomposeWithReport(instruction);
    std::printf(
        "[llama-server] decomposeWithReport('%s'): %.1f ms, from_lvlm=%d\n", instruction,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
        report.hasValue() && report->from_lvlm ? 1 : 0);
    ASSERT_TRUE(report.hasValue()) << report.status().toString();
    if (report->from_lvlm) {
      EXPECT_EQ(report->decomposition.source, "lvlm:tiny-random");
      continue;
    }
    // A random model says random things: the checks on meaning may reject it, but the reply
    // reached the parser in the schema's form (no transport, JSON or type errors).
    const std::string& why = report->fallback_reason;
    EXPECT_NE(why.find("LVLM reply rejected"), std::string::npos) << why;
    for (const char* form_error : {"not valid JSON", "unknown key", "is not a string",
                                   "is not a boolean", "is not an array", "not a known relation"}) {
      EXPECT_EQ(why.find(form_error), std::string::npos) << why;
    }
    EXPECT_EQ(report->decomposition.source, "rules");
  }
}

TEST_F(LlamaServer, ImageRequestWithoutVisionModelIsAnError) {
  auto prompts = PromptSet::load(kDataDir, "validate");
  ASSERT_TRUE(prompts.hasValue());
  LvlmValidator validator(std::make_unique<LvlmClient>(config()), std::move(*prompts));
  std::vector<std::uint8_t> rgb(32 * 32 * 3, 128);
  ValidationRequest request;
  request.image.rgb = {rgb.data(), 32, 32};
  request.box = {4, 4, 20, 20};
  request.instruction = "the cup on the table";
  request.decomposition.primary = "cup";
  request.decomposition.query_set = {"cup", "table"};
  auto result = validator.validate(request);
  // No mmproj: llama-server refuses image input. The client reports it; nothing crashes.
  EXPECT_FALSE(result.hasValue());
}

}  // namespace
}  // namespace divnav
