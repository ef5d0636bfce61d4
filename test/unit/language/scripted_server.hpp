#pragma once
// A scripted OpenAI-compatible HTTP server on 127.0.0.1 (ephemeral port), inside the test process.
// Each request to POST /v1/chat/completions takes the next scripted reply; every request is
// recorded.

#include <httplib.h>

#include <chrono>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "divnav/language/lvlm_client.hpp"

namespace divnav::test {

struct ScriptedReply {
  int status = 200;
  std::string body;
  int delay_ms = 0;              ///< Sleep before answering (timeouts).
  int drip_bytes_per_100ms = 0;  ///< If > 0, send the body this slowly (a 1 B/s-style server).
  std::string retry_after;       ///< Retry-After header value, if not empty.
};

struct RecordedRequest {
  std::string path;
  std::string body;
  std::string authorization;
};

/// The body of a chat completion whose message content is `content`.
inline std::string chatReply(const std::string& content, const std::string& finish = "stop") {
  return nlohmann::json{{"id", "chatcmpl-test"},
                        {"object", "chat.completion"},
                        {"choices",
                         {{{"index", 0},
                           {"message", {{"role", "assistant"}, {"content", content}}},
                           {"finish_reason", finish}}}}}
      .dump();
}

class ScriptedServer {
 public:
  ScriptedServer() {
    server_.Post(
        "/v1/chat/completions", [this](const httplib::Request& req, httplib::Response& res) {
          ScriptedReply reply;
          {
            std::lock_guard<std::mutex> lock(mutex_);
            requests_.push_back({req.path, req.body, req.get_header_value("Authorization")});
            if (script_.empty()) {
              reply = {500, "{\"error\": \"script exhausted\"}", 0, 0, ""};
            } else {
              reply = script_.front();
              script_.pop_front();
            }
          }
          if (reply.delay_ms > 0)
            std::this_thread::sleep_for(std::chrono::milliseconds(reply.delay_ms));
          res.status = reply.status;
          if (!reply.retry_after.empty()) res.set_header("Retry-After", reply.retry_after);
          if (reply.drip_bytes_per_100ms > 0) {
            auto body = std::make_shared<std::string>(reply.body);
            const auto step = static_cast<std::size_t>(reply.drip_bytes_per_100ms);
            res.set_content_provider(
                body->size(), "application/json",
                [body, step](std::size_t offset, std::size_t, httplib::DataSink& sink) {
                  std::this_thread::sleep_for(std::chrono::milliseconds(100));
                  const std::size_t n = std::min(step, body->size() - offset);
                  return sink.write(body->data() + offset, n);
                });
          } else {
            res.set_content(reply.body, "application/json");
          }
        });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    for (int i = 0; i < 200 && !server_.is_running(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~ScriptedServer() { stop(); }
  ScriptedServer(const ScriptedServer&) = delete;
  ScriptedServer& operator=(const ScriptedServer&) = delete;

  void stop() {
    if (thread_.joinable()) {
      server_.stop();
      thread_.join();
    }
  }
  void push(ScriptedReply reply) {
    std::lock_guard<std::mutex> lock(mutex_);
    script_.push_back(std::move(reply));
  }
  void pushContent(const std::string& content) { push({200, chatReply(content), 0, 0, ""}); }
  std::string baseUrl() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  int port() const { return port_; }
  std::vector<RecordedRequest> requests() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_;
  }
  std::size_t requestCount() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_.size();
  }

 private:
  httplib::Server server_;
  int port_ = -1;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::deque<ScriptedReply> script_;
  std::vector<RecordedRequest> requests_;
};

/// A clock that only moves when told to (or when the client "sleeps").
struct FakeTime {
  std::chrono::steady_clock::time_point now{};
  std::vector<std::chrono::milliseconds> sleeps;
  CircuitBreaker::Clock clock() {
    return [this] { return now; };
  }
  LvlmClient::SleepFn sleeper() {
    return [this](std::chrono::milliseconds d) {
      sleeps.push_back(d);
      now += d;
    };
  }
};

}  // namespace divnav::test
