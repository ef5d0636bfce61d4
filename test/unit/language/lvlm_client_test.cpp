// The chat-completions client against a scripted server on 127.0.0.1: success, timeouts, HTTP
// errors, malformed replies, oversized replies, retries with backoff and the circuit breaker.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "divnav/language/lvlm_client.hpp"
#include "scripted_server.hpp"

namespace divnav {
namespace {

using nlohmann::json;
using test::chatReply;
using test::FakeTime;
using test::ScriptedReply;
using test::ScriptedServer;

const json kMessages = json::array({{{"role", "user"}, {"content", "hello"}}});
const json kSchema = {{"type", "object"},
                      {"properties", {{"ok", {{"type", "boolean"}}}}},
                      {"required", {"ok"}},
                      {"additionalProperties", false}};

LvlmConfig testConfig(const ScriptedServer& server) {
  LvlmConfig c;
  c.base_url = server.baseUrl();
  c.model = "test-model";
  c.api_key_env = "DIVNAV_TEST_LVLM_KEY";
  c.http.connect_timeout_ms = 500;
  c.http.total_timeout_ms = 1500;
  c.max_attempts = 3;
  c.backoff_initial = std::chrono::milliseconds(100);
  c.backoff_factor = 2.0;
  c.backoff_max = std::chrono::milliseconds(250);
  c.breaker.failure_threshold = 100;
  return c;
}

TEST(LvlmClient, SuccessSendsAStrictStructuredOutputRequest) {
  ScriptedServer server;
  server.push({200, chatReply("{\"ok\": true}"), 0, 0, ""});
  FakeTime time;
  setenv("DIVNAV_TEST_LVLM_KEY", "secret-123", 1);
  LvlmClient client(testConfig(server), time.clock(), time.sleeper());
  LvlmCallStats stats;
  auto content = client.complete(kMessages, "check", kSchema, &stats);
  unsetenv("DIVNAV_TEST_LVLM_KEY");
  ASSERT_TRUE(content.hasValue()) << content.status().toString();
  EXPECT_EQ(*content, "{\"ok\": true}");
  EXPECT_EQ(stats.attempts, 1);
  EXPECT_TRUE(time.sleeps.empty());
  ASSERT_EQ(server.requestCount(), 1u);
  const auto request = server.requests()[0];
  EXPECT_EQ(request.path, "/v1/chat/completions");
  EXPECT_EQ(request.authorization, "Bearer secret-123");
  const json body = json::parse(request.body);
  EXPECT_EQ(body["model"], "test-model");
  EXPECT_EQ(body["temperature"], 0.0);
  EXPECT_EQ(body["max_tokens"], 256);
  EXPECT_EQ(body["stream"], false);
  EXPECT_EQ(body["messages"], kMessages);
  EXPECT_EQ(body["response_format"]["type"], "json_schema");
  EXPECT_EQ(body["response_format"]["json_schema"]["name"], "check");
  EXPECT_EQ(body["response_format"]["json_schema"]["strict"], true);
  EXPECT_EQ(body["response_format"]["json_schema"]["schema"], kSchema);
}

TEST(LvlmClient, NoAuthorizationHeaderWithoutKey) {
  ScriptedServer server;
  server.push({200, chatReply("{}"), 0, 0, ""});
  unsetenv("DIVNAV_TEST_LVLM_KEY");
  LvlmClient client(testConfig(server));
  ASSERT_TRUE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(server.requests()[0].authorization, "");
}

TEST(LvlmClient, TimeoutWhenTheServerIsSlowerThanTheClient) {
  ScriptedServer server;
  server.push({200, chatReply("{}"), 700, 0, ""});
  LvlmConfig config = testConfig(server);
  config.http.total_timeout_ms = 150;
  config.max_attempts = 1;
  LvlmClient client(config);
  auto content = client.complete(kMessages, "check", kSchema);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(content.status().code(), ErrorCode::kTimeout) << content.status().toString();
}

TEST(LvlmClient, SlowDripReplyIsCutByTheTotalTimeout) {
  ScriptedServer server;
  server.push({200, chatReply("{\"ok\": true}"), 0, 1, ""});  // 10 bytes per second
  LvlmConfig config = testConfig(server);
  config.http.total_timeout_ms = 300;
  config.max_attempts = 1;
  LvlmClient client(config);
  auto content = client.complete(kMessages, "check", kSchema);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(content.status().code(), ErrorCode::kTimeout) << content.status().toString();
}

TEST(LvlmClient, RetriesHttp500ThenSucceeds) {
  ScriptedServer server;
  server.push({500, "{\"error\": \"boom\"}", 0, 0, ""});
  server.push({200, chatReply("{\"ok\": false}"), 0, 0, ""});
  FakeTime time;
  LvlmClient client(testConfig(server), time.clock(), time.sleeper());
  LvlmCallStats stats;
  auto content = client.complete(kMessages, "check", kSchema, &stats);
  ASSERT_TRUE(content.hasValue()) << content.status().toString();
  EXPECT_EQ(*content, "{\"ok\": false}");
  EXPECT_EQ(stats.attempts, 2);
  ASSERT_EQ(time.sleeps.size(), 1u);
  EXPECT_EQ(time.sleeps[0], std::chrono::milliseconds(100));
}

TEST(LvlmClient, Http429IsRetriedWithExponentialBackoffThenFails) {
  ScriptedServer server;
  for (int i = 0; i < 4; ++i) server.push({429, "{\"error\": \"slow down\"}", 0, 0, ""});
  FakeTime time;
  LvlmConfig config = testConfig(server);
  config.max_attempts = 4;
  LvlmClient client(config, time.clock(), time.sleeper());
  LvlmCallStats stats;
  auto content = client.complete(kMessages, "check", kSchema, &stats);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(content.status().code(), ErrorCode::kIo);
  EXPECT_NE(content.status().message().find("HTTP 429"), std::string::npos);
  EXPECT_EQ(stats.attempts, 4);
  EXPECT_EQ(stats.last_http_status, 429);
  EXPECT_EQ(server.requestCount(), 4u);
  // 100, 200, then capped at 250.
  EXPECT_EQ(time.sleeps, (std::vector<std::chrono::milliseconds>{std::chrono::milliseconds(100),
                                                                 std::chrono::milliseconds(200),
                                                                 std::chrono::milliseconds(250)}));
}

TEST(LvlmClient, RetryAfterReplacesTheBackoffUpToItsCap) {
  ScriptedServer server;
  server.push({429, "{}", 0, 0, "0"});
  server.push({503, "{}", 0, 0, "120"});  // capped at backoff_max (250 ms)
  server.push({429, "{}", 0, 0, "Wed, 21 Oct 2026 07:28:00 GMT"});  // date form: ignored
  server.push({200, chatReply("{}"), 0, 0, ""});
  FakeTime time;
  LvlmConfig config = testConfig(server);
  config.max_attempts = 4;
  LvlmClient client(config, time.clock(), time.sleeper());
  ASSERT_TRUE(client.complete(kMessages, "check", kSchema).hasValue());
  // Waits: Retry-After 0 s, Retry-After capped, then our own schedule (third wait: 100*2*2 -> 250).
  EXPECT_EQ(time.sleeps, (std::vector<std::chrono::milliseconds>{std::chrono::milliseconds(0),
                                                                 std::chrono::milliseconds(250),
                                                                 std::chrono::milliseconds(250)}));
}

TEST(LvlmClient, Http400IsNotRetried) {
  ScriptedServer server;
  server.push({400, "{\"error\": \"image input is not supported\"}", 0, 0, ""});
  FakeTime time;
  LvlmClient client(testConfig(server), time.clock(), time.sleeper());
  LvlmCallStats stats;
  auto content = client.complete(kMessages, "check", kSchema, &stats);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(stats.attempts, 1);
  EXPECT_NE(content.status().message().find("image input is not supported"), std::string::npos);
  EXPECT_TRUE(time.sleeps.empty());
}

TEST(LvlmClient, MalformedRepliesAreParseErrors) {
  const std::vector<std::string> bodies = {
      "{\"choices\": [",                                      // truncated JSON
      "not json at all",                                      // not JSON
      "[1, 2, 3]",                                            // not an object
      "{\"choices\": []}",                                    // no choice
      "{\"choices\": [{\"message\": {\"content\": null}}]}",  // refusal / null content
      "{\"choices\": [{\"message\": {\"content\": 42}}]}",    // wrong type
      "{\"choices\": [{\"text\": \"hi\"}]}",                  // completion API, not chat
      chatReply("{\"ok\": tr", "length"),                     // cut at max_tokens
  };
  for (const std::string& body : bodies) {
    ScriptedServer server;
    server.push({200, body, 0, 0, ""});
    LvlmClient client(testConfig(server));
    LvlmCallStats stats;
    auto content = client.complete(kMessages, "check", kSchema, &stats);
    ASSERT_FALSE(content.hasValue()) << body;
    EXPECT_EQ(content.status().code(), ErrorCode::kParse) << body;
    EXPECT_EQ(stats.attempts, 1) << body;  // a bad reply is not retried
  }
}

TEST(LvlmClient, OversizedReplyIsRejected) {
  ScriptedServer server;
  server.push({200, chatReply(std::string(10 * 1024 * 1024, 'x')), 0, 0, ""});
  LvlmConfig config = testConfig(server);
  config.http.max_response_bytes = 64 * 1024;
  config.http.total_timeout_ms = 5000;
  LvlmClient client(config);
  auto content = client.complete(kMessages, "check", kSchema);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(content.status().code(), ErrorCode::kOutOfRange) << content.status().toString();
}

TEST(LvlmClient, ConnectionRefusedIsUnavailable) {
  int port = 0;
  {
    ScriptedServer gone;
    port = gone.port();
  }
  LvlmConfig config;
  config.base_url = "http://127.0.0.1:" + std::to_string(port) + "/v1";
  config.max_attempts = 2;
  FakeTime time;
  LvlmClient client(config, time.clock(), time.sleeper());
  auto content = client.complete(kMessages, "check", kSchema);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(content.status().code(), ErrorCode::kUnavailable) << content.status().toString();
  EXPECT_EQ(time.sleeps.size(), 1u);
}

TEST(LvlmClient, BadUrlIsRejected) {
  LvlmConfig config;
  config.base_url = "file:///etc";
  LvlmClient client(config);
  auto content = client.complete(kMessages, "check", kSchema);
  ASSERT_FALSE(content.hasValue());
  EXPECT_EQ(content.status().code(), ErrorCode::kInvalidArgument);
}

TEST(LvlmClient, CircuitBreakerOpensAndRecovers) {
  ScriptedServer server;
  FakeTime time;
  LvlmConfig config = testConfig(server);
  config.max_attempts = 1;
  config.breaker.failure_threshold = 2;
  config.breaker.cooldown = std::chrono::milliseconds(1000);
  LvlmClient client(config, time.clock(), time.sleeper());

  server.push({500, "{}", 0, 0, ""});
  server.push({503, "{}", 0, 0, ""});
  EXPECT_FALSE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(client.breaker().state(), CircuitBreaker::State::kClosed);
  EXPECT_FALSE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(client.breaker().state(), CircuitBreaker::State::kOpen);

  // Open: no request reaches the server.
  auto blocked = client.complete(kMessages, "check", kSchema);
  ASSERT_FALSE(blocked.hasValue());
  EXPECT_EQ(blocked.status().code(), ErrorCode::kUnavailable);
  EXPECT_NE(blocked.status().message().find("circuit breaker is open"), std::string::npos);
  EXPECT_EQ(server.requestCount(), 2u);
  time.now += std::chrono::milliseconds(999);
  EXPECT_FALSE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(server.requestCount(), 2u);

  // After the cool-down one trial goes through; it fails, so the breaker opens again.
  time.now += std::chrono::milliseconds(1);
  server.push({500, "{}", 0, 0, ""});
  EXPECT_FALSE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(server.requestCount(), 3u);
  EXPECT_EQ(client.breaker().state(), CircuitBreaker::State::kOpen);
  EXPECT_FALSE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(server.requestCount(), 3u);

  // Next trial succeeds: closed again, requests flow.
  time.now += std::chrono::milliseconds(1000);
  server.push({200, chatReply("{\"ok\": true}"), 0, 0, ""});
  EXPECT_TRUE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(client.breaker().state(), CircuitBreaker::State::kClosed);
  EXPECT_EQ(client.breaker().consecutiveFailures(), 0);
  server.push({200, chatReply("{\"ok\": true}"), 0, 0, ""});
  EXPECT_TRUE(client.complete(kMessages, "check", kSchema).hasValue());
  EXPECT_EQ(server.requestCount(), 5u);
}

TEST(CircuitBreaker, HalfOpenAllowsOneTrialAtATime) {
  FakeTime time;
  CircuitBreaker breaker({1, std::chrono::milliseconds(10)}, time.clock());
  EXPECT_TRUE(breaker.allowRequest());
  breaker.recordFailure();
  EXPECT_FALSE(breaker.allowRequest());
  time.now += std::chrono::milliseconds(10);
  EXPECT_TRUE(breaker.allowRequest());
  EXPECT_EQ(breaker.state(), CircuitBreaker::State::kHalfOpen);
  EXPECT_FALSE(breaker.allowRequest());  // the trial is in flight
  breaker.recordSuccess();
  EXPECT_TRUE(breaker.allowRequest());
  EXPECT_STREQ(circuitStateName(breaker.state()), "closed");
}

}  // namespace
}  // namespace divnav
