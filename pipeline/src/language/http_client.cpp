#include "divnav/language/http_client.hpp"

#include <curl/curl.h>

#include <mutex>

namespace divnav {
namespace {

void globalInitOnce() {
  static std::once_flag flag;
  std::call_once(flag, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

struct WriteState {
  std::string* body = nullptr;
  std::size_t cap = 0;
  bool overflow = false;
};

std::size_t writeCallback(char* data, std::size_t size, std::size_t nmemb, void* user) {
  auto* state = static_cast<WriteState*>(user);
  const std::size_t n = size * nmemb;
  if (state->body->size() + n > state->cap) {
    state->overflow = true;
    return 0;  // makes curl stop with CURLE_WRITE_ERROR
  }
  state->body->append(data, n);
  return n;
}

/// Picks "Retry-After: <seconds>" out of the response headers.
std::size_t headerCallback(char* data, std::size_t size, std::size_t nmemb, void* user) {
  auto* response = static_cast<HttpResponse*>(user);
  const std::size_t n = size * nmemb;
  const std::string_view line(data, n);
  constexpr std::string_view kName = "retry-after:";
  if (line.size() > kName.size()) {
    bool match = true;
    for (std::size_t i = 0; i < kName.size() && match; ++i) {
      const char c = line[i];
      match = ((c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c) == kName[i];
    }
    if (match) {
      long value = 0;
      bool digits = false;
      for (std::size_t i = kName.size(); i < line.size(); ++i) {
        const char c = line[i];
        if (c >= '0' && c <= '9' && value < 1000000) {
          value = value * 10 + (c - '0');
          digits = true;
        } else if (c != ' ' && c != '\t' && c != '\r' && c != '\n') {
          digits = false;  // an HTTP date or garbage: ignored
          break;
        }
      }
      response->retry_after_s = digits ? value : -1;
    }
  }
  return n;
}

}  // namespace

struct CurlHttpClient::Impl {
  CURL* handle = nullptr;
};

CurlHttpClient::CurlHttpClient(HttpClientConfig config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  globalInitOnce();
  impl_->handle = curl_easy_init();
}

CurlHttpClient::~CurlHttpClient() {
  if (impl_->handle != nullptr) curl_easy_cleanup(impl_->handle);
}

Expected<HttpResponse> CurlHttpClient::post(const std::string& url, const std::string& body,
                                            const std::vector<std::string>& headers) {
  if (impl_->handle == nullptr) return Status(ErrorCode::kInternal, "curl_easy_init failed");
  if (!(url.starts_with("http://") || url.starts_with("https://"))) {
    return Status(ErrorCode::kInvalidArgument,
                  "URL '" + url + "' must start with http:// or https://");
  }
  CURL* h = impl_->handle;
  curl_easy_reset(h);
  HttpResponse response;
  WriteState state{&response.body, config_.max_response_bytes, false};

  curl_slist* header_list = nullptr;
  for (const std::string& line : headers)
    header_list = curl_slist_append(header_list, line.c_str());

  curl_easy_setopt(h, CURLOPT_URL, url.c_str());
  curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http,https");
  curl_easy_setopt(h, CURLOPT_FOLLOWLOCATION, 0L);
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, config_.connect_timeout_ms);
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, config_.total_timeout_ms);
  curl_easy_setopt(h, CURLOPT_POST, 1L);
  curl_easy_setopt(h, CURLOPT_POSTFIELDS, body.data());
  curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, header_list);
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, &writeCallback);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &state);
  curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, &headerCallback);
  curl_easy_setopt(h, CURLOPT_HEADERDATA, &response);
  curl_easy_setopt(h, CURLOPT_MAXFILESIZE_LARGE,
                   static_cast<curl_off_t>(config_.max_response_bytes));

  const CURLcode rc = curl_easy_perform(h);
  curl_slist_free_all(header_list);
  curl_easy_setopt(h, CURLOPT_HTTPHEADER, nullptr);

  if (state.overflow || rc == CURLE_FILESIZE_EXCEEDED) {
    return Status(ErrorCode::kOutOfRange, "reply from " + url + " is larger than " +
                                              std::to_string(config_.max_response_bytes) +
                                              " bytes");
  }
  if (rc != CURLE_OK) {
    const std::string what = std::string(curl_easy_strerror(rc)) + " (" + url + ")";
    switch (rc) {
      case CURLE_OPERATION_TIMEDOUT:
        return Status(ErrorCode::kTimeout, "HTTP request timed out after at most " +
                                               std::to_string(config_.total_timeout_ms) +
                                               " ms: " + what);
      case CURLE_COULDNT_CONNECT:
      case CURLE_COULDNT_RESOLVE_HOST:
      case CURLE_COULDNT_RESOLVE_PROXY:
        return Status(ErrorCode::kUnavailable, "cannot reach the server: " + what);
      case CURLE_URL_MALFORMAT:
      case CURLE_UNSUPPORTED_PROTOCOL:
        return Status(ErrorCode::kInvalidArgument, "bad URL: " + what);
      default:
        return Status(ErrorCode::kIo, "HTTP request failed: " + what);
    }
  }
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &response.status);
  return response;
}

}  // namespace divnav
