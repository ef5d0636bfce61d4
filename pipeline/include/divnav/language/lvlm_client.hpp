#pragma once
/// @file lvlm_client.hpp
/// Client of the OpenAI-compatible chat-completions API (llama.cpp's llama-server, Ollama /v1,
/// vLLM, hosted models): structured JSON output with a strict JSON schema, temperature 0,
/// bounded retries with exponential backoff and a circuit breaker.

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "divnav/core/status.hpp"
#include "divnav/language/circuit_breaker.hpp"
#include "divnav/language/http_client.hpp"

namespace divnav {

struct LvlmConfig {
  std::string base_url =
      "http://127.0.0.1:8080/v1";  ///< POSTs go to base_url + "/chat/completions".
  std::string model;               ///< Sent as "model"; may be empty for llama-server.
  /// Name of the environment variable holding the API key (sent as "Authorization: Bearer");
  /// unset or empty variable: no Authorization header. The key itself is never logged.
  std::string api_key_env = "DIVNAV_LVLM_API_KEY";
  double temperature = 0.0;
  int max_tokens = 256;
  HttpClientConfig http;
  int max_attempts = 3;                            ///< Attempts per call, retries included (>= 1).
  std::chrono::milliseconds backoff_initial{200};  ///< Wait before the first retry.
  double backoff_factor = 2.0;                     ///< Each further wait is this much longer...
  std::chrono::milliseconds backoff_max{2000};     ///< ...up to this.
  CircuitBreakerConfig breaker;
};

/// One call's outcome, for logs and tests.
struct LvlmCallStats {
  int attempts = 0;
  long last_http_status = 0;
};

/// The content string of a chat-completions reply body (choices[0].message.content), strictly:
/// kParse naming what is missing (not JSON, no choices, cut off at max_tokens, no string content).
/// Thread safe.
Expected<std::string> extractChatContent(const std::string& body);

/// NOT thread safe (one request at a time); the breaker inside is thread safe.
class LvlmClient {
 public:
  using SleepFn = std::function<void(std::chrono::milliseconds)>;

  /// `clock` drives the circuit breaker, `sleep` the backoff waits; both injectable for tests
  /// (defaults: steady_clock and std::this_thread::sleep_for).
  explicit LvlmClient(LvlmConfig config, CircuitBreaker::Clock clock = {}, SleepFn sleep = {});

  /// Sends the messages with `response_format` {type: json_schema, json_schema: {name, strict:
  /// true, schema}} and returns `choices[0].message.content` (a string; the caller parses it).
  /// Retries transport errors, HTTP 429 and 5xx with backoff (a Retry-After header in seconds
  /// replaces the wait, capped at backoff_max); never retries other 4xx or a bad
  /// reply. Errors: kUnavailable (breaker open, or the service is down), kTimeout, kOutOfRange
  /// (reply too large), kParse (reply is not a chat completion, or was cut at max_tokens),
  /// kIo (HTTP error status or transport failure). Each failed call counts once for the breaker.
  Expected<std::string> complete(const nlohmann::json& messages, const std::string& schema_name,
                                 const nlohmann::json& schema, LvlmCallStats* stats = nullptr);

  /// The request body complete() sends (for tests and logs).
  nlohmann::json requestBody(const nlohmann::json& messages, const std::string& schema_name,
                             const nlohmann::json& schema) const;

  const LvlmConfig& config() const noexcept { return config_; }
  CircuitBreaker& breaker() noexcept { return breaker_; }

 private:
  LvlmConfig config_;
  CircuitBreaker breaker_;
  SleepFn sleep_;
  CurlHttpClient http_;
};

}  // namespace divnav
