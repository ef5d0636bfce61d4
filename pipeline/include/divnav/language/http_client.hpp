#pragma once
/// @file http_client.hpp
/// A small blocking HTTP POST client on libcurl with hard limits: connect and total timeouts,
/// no signals (CURLOPT_NOSIGNAL), no redirects, http/https only, a cap on the reply size.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav {

struct HttpClientConfig {
  long connect_timeout_ms = 1000;               ///< TCP/TLS connection set-up.
  long total_timeout_ms = 1900;                 ///< Whole request, including a slow reply (1 B/s).
  std::size_t max_response_bytes = 256 * 1024;  ///< Larger replies are cut off and rejected.
};

struct HttpResponse {
  long status = 0;   ///< HTTP status code.
  std::string body;  ///< At most max_response_bytes.
  /// The Retry-After header in seconds (delta-seconds form only); -1 if absent or not a number.
  long retry_after_s = -1;
};

/// One libcurl easy handle, reused between requests (keeps the connection alive).
/// NOT thread safe: one request at a time per object.
class CurlHttpClient {
 public:
  explicit CurlHttpClient(HttpClientConfig config = {});
  ~CurlHttpClient();
  CurlHttpClient(const CurlHttpClient&) = delete;
  CurlHttpClient& operator=(const CurlHttpClient&) = delete;

  /// POSTs `body` to `url` with the given extra header lines ("Name: value"). Any HTTP status is a
  /// value (the caller decides); transport failures are errors:
  /// kTimeout (connect or total timeout), kUnavailable (cannot connect or resolve),
  /// kOutOfRange (reply larger than max_response_bytes), kInvalidArgument (bad URL or scheme),
  /// kIo (anything else, e.g. connection reset).
  Expected<HttpResponse> post(const std::string& url, const std::string& body,
                              const std::vector<std::string>& headers);

  const HttpClientConfig& config() const noexcept { return config_; }

 private:
  struct Impl;
  HttpClientConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace divnav
