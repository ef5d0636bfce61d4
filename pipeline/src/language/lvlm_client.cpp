#include "divnav/language/lvlm_client.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <thread>
#include <utility>

namespace divnav {
namespace {

using nlohmann::json;

bool retryableStatus(long status) { return status == 429 || (status >= 500 && status <= 599); }

bool retryableError(ErrorCode code) {
  return code == ErrorCode::kTimeout || code == ErrorCode::kUnavailable || code == ErrorCode::kIo;
}

}  // namespace

Expected<std::string> extractChatContent(const std::string& body) {
  const json reply = json::parse(body, nullptr, false);
  if (reply.is_discarded()) return Status(ErrorCode::kParse, "reply body is not valid JSON");
  if (!reply.is_object()) return Status(ErrorCode::kParse, "reply body is not a JSON object");
  const auto choices = reply.find("choices");
  if (choices == reply.end() || !choices->is_array() || choices->empty()) {
    return Status(ErrorCode::kParse, "reply has no 'choices'");
  }
  const json& first = (*choices)[0];
  if (!first.is_object()) return Status(ErrorCode::kParse, "choices[0] is not an object");
  const auto finish = first.find("finish_reason");
  if (finish != first.end() && finish->is_string() && *finish == "length") {
    return Status(ErrorCode::kParse, "reply was cut off at max_tokens (finish_reason 'length')");
  }
  const auto message = first.find("message");
  if (message == first.end() || !message->is_object()) {
    return Status(ErrorCode::kParse, "choices[0] has no 'message' object");
  }
  const auto content = message->find("content");
  if (content == message->end() || !content->is_string()) {
    return Status(ErrorCode::kParse, "choices[0].message.content is not a string");
  }
  return content->get<std::string>();
}

LvlmClient::LvlmClient(LvlmConfig config, CircuitBreaker::Clock clock, SleepFn sleep)
    : config_(std::move(config)),
      breaker_(config_.breaker, std::move(clock)),
      sleep_(std::move(sleep)),
      http_(config_.http) {
  if (!sleep_) sleep_ = [](std::chrono::milliseconds d) { std::this_thread::sleep_for(d); };
  config_.max_attempts = std::max(1, config_.max_attempts);
  while (!config_.base_url.empty() && config_.base_url.back() == '/') config_.base_url.pop_back();
}

json LvlmClient::requestBody(const json& messages, const std::string& schema_name,
                             const json& schema) const {
  json body = {{"messages", messages},
               {"temperature", config_.temperature},
               {"max_tokens", config_.max_tokens},
               {"stream", false},
               {"response_format",
                {{"type", "json_schema"},
                 {"json_schema", {{"name", schema_name}, {"strict", true}, {"schema", schema}}}}}};
  if (!config_.model.empty()) body["model"] = config_.model;
  return body;
}

Expected<std::string> LvlmClient::complete(const json& messages, const std::string& schema_name,
                                           const json& schema, LvlmCallStats* stats) {
  LvlmCallStats local;
  LvlmCallStats& st = stats != nullptr ? *stats : local;
  st = {};
  if (!breaker_.allowRequest()) {
    return Status(ErrorCode::kUnavailable, "LVLM circuit breaker is open after " +
                                               std::to_string(breaker_.consecutiveFailures()) +
                                               " consecutive failures; not calling " +
                                               config_.base_url);
  }
  const std::string url = config_.base_url + "/chat/completions";
  const std::string body = requestBody(messages, schema_name, schema)
                               .dump(-1, ' ', true, json::error_handler_t::replace);
  std::vector<std::string> headers = {"Content-Type: application/json", "Accept: application/json"};
  if (!config_.api_key_env.empty()) {
    const char* key = std::getenv(config_.api_key_env.c_str());
    if (key != nullptr && *key != '\0')
      headers.push_back(std::string("Authorization: Bearer ") + key);
  }

  Status last_error;
  std::chrono::milliseconds wait = config_.backoff_initial;
  long retry_after_s = -1;
  for (int attempt = 1; attempt <= config_.max_attempts; ++attempt) {
    st.attempts = attempt;
    if (attempt > 1) {
      // A server's Retry-After wins over our schedule, but never beyond backoff_max.
      const std::chrono::milliseconds pause =
          retry_after_s >= 0 ? std::min<std::chrono::milliseconds>(
                                   std::chrono::seconds(retry_after_s), config_.backoff_max)
                             : wait;
      sleep_(pause);
      const auto next =
          std::chrono::duration_cast<std::chrono::milliseconds>(wait * config_.backoff_factor);
      wait = std::min(next, config_.backoff_max);
    }
    retry_after_s = -1;
    auto response = http_.post(url, body, headers);
    bool retry = false;
    if (!response) {
      last_error = response.status();
      retry = retryableError(last_error.code());
    } else {
      st.last_http_status = response->status;
      if (response->status == 200) {
        auto content = extractChatContent(response->body);
        if (content) {
          breaker_.recordSuccess();
          return content;
        }
        last_error = content.status();
      } else {
        std::string snippet = response->body.substr(0, 200);
        std::replace_if(
            snippet.begin(), snippet.end(),
            [](char c) { return static_cast<unsigned char>(c) < 0x20; }, ' ');
        last_error = Status(ErrorCode::kIo, "HTTP " + std::to_string(response->status) + " from " +
                                                url + ": " + snippet);
        retry = retryableStatus(response->status);
        retry_after_s = response->retry_after_s;
      }
    }
    if (!retry) break;
    if (attempt < config_.max_attempts) {
      spdlog::debug("lvlm: attempt {} of {} failed ({}); retrying", attempt, config_.max_attempts,
                    last_error.toString());
    }
  }
  breaker_.recordFailure();
  return last_error;
}

}  // namespace divnav
