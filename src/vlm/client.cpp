#include "vlm/client.hpp"

#include "vlm/stream.hpp"

#include <curl/curl.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <memory>
#include <thread>
#include <variant>

namespace rekep::vlm {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string secs(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

// The request body of the chat-completions protocol.
std::string request_body(const ClientOptions& o, const std::vector<ChatMessage>& messages) {
  json msgs = json::array();
  for (const ChatMessage& m : messages) {
    if (m.png.empty()) {
      msgs.push_back({{"role", m.role}, {"content", m.text}});
    } else {
      json parts = json::array();
      parts.push_back({{"type", "text"}, {"text", m.text}});
      parts.push_back(
          {{"type", "image_url"}, {"image_url", {{"url", "data:image/png;base64," + base64_encode(m.png)}}}});
      msgs.push_back({{"role", m.role}, {"content", parts}});
    }
  }
  json body = {{"model", o.model},
               {"messages", msgs},
               {"temperature", o.temperature},
               {"max_tokens", o.max_tokens},
               {"stream", o.stream}};
  return body.dump();
}

// State of one HTTP attempt, filled by libcurl's callbacks.
struct Attempt {
  const ClientOptions* options = nullptr;
  Clock::time_point t0;
  long status = 0;
  bool sse = false;  // decided at the first body byte from the Content-Type
  bool started = false;
  std::string body;  // non-SSE bodies and error bodies
  EventStream events;
  double retry_after = -1.0;  // s, from Retry-After / retry-after-ms
  double last_progress = -1.0;
  std::size_t max_content = 0, max_wire = 0, wire = 0;  // answer_bound(*options), bytes received so far
  std::optional<std::string> too_long;                  // passed a bound: stop the transfer

  void progress() {
    if (!options->progress) return;
    const double t = since(t0);
    if (t - last_progress < 0.1) return;
    last_progress = t;
    options->progress(t, events.answer().content.size(), false);
  }
};

std::size_t on_body(char* p, std::size_t size, std::size_t n, void* user) {
  auto* a = static_cast<Attempt*>(user);
  const std::size_t bytes = size * n;
  if (!a->started) {
    a->started = true;
    a->sse = a->options->stream && a->status >= 200 && a->status < 300;
    if (a->sse) {
      // A server that ignores "stream": true answers with plain JSON; read it as such.
      if (a->body.empty() && bytes > 0 && p[0] == '{') a->sse = false;
    }
  }
  a->wire += bytes;
  if (a->wire > a->max_wire) {
    a->too_long = std::to_string(a->wire) + " bytes received, past the bound of " + std::to_string(a->max_wire);
    return 0;
  }
  if (a->sse) {
    a->events.feed(std::string_view(p, bytes));
    a->progress();
    if (a->events.malformed()) return 0;
    if (a->events.answer().content.size() > a->max_content) {
      a->too_long = std::to_string(a->events.answer().content.size()) + " bytes of answer text, past the bound of " +
                    std::to_string(a->max_content);
      return 0;
    }
  } else {
    a->body.append(p, bytes);
  }
  return bytes;
}

std::size_t on_header(char* p, std::size_t size, std::size_t n, void* user) {
  auto* a = static_cast<Attempt*>(user);
  const std::string line(p, size * n);
  if (line.rfind("HTTP/", 0) == 0) {  // a new status line (after 100 Continue or a redirect): start over
    const auto sp = line.find(' ');
    a->status = sp == std::string::npos ? 0 : std::atol(line.c_str() + sp + 1);
    a->retry_after = -1.0;
    return size * n;
  }
  const auto colon = line.find(':');
  if (colon == std::string::npos) return size * n;
  const std::string name = lower(trim(line.substr(0, colon)));
  const std::string value = trim(line.substr(colon + 1));
  if (name == "retry-after-ms") {
    char* end = nullptr;
    const double ms = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && ms >= 0) a->retry_after = ms / 1000.0;
  } else if (name == "retry-after" && a->retry_after < 0) {
    char* end = nullptr;
    const double s = std::strtod(value.c_str(), &end);
    if (end != value.c_str() && *end == '\0' && s >= 0) {
      a->retry_after = s;
    } else {  // an HTTP date
      const std::time_t when = curl_getdate(value.c_str(), nullptr);
      if (when != -1) a->retry_after = std::max(0.0, std::difftime(when, std::time(nullptr)));
    }
  }
  return size * n;
}

struct CurlDeleter {
  void operator()(CURL* c) const { curl_easy_cleanup(c); }
};
struct SlistDeleter {
  void operator()(curl_slist* s) const { curl_slist_free_all(s); }
};

void global_init() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (curl_global_init(CURL_GLOBAL_DEFAULT) != CURLE_OK)
      throw VlmError(ErrorKind::network, "libcurl could not be initialised");
  });
}

// One failed attempt: what went wrong and whether another attempt may help.
struct Failure {
  ErrorKind kind;
  std::string what;
  double retry_after = -1.0;
  bool retryable() const {
    return kind == ErrorKind::rate_limited || kind == ErrorKind::server || kind == ErrorKind::network;
  }
};

std::string http_what(long status, const std::string& url, const std::string& model, const std::string& body) {
  const std::string msg = server_message(body);
  const std::string at = " from " + url;
  switch (status) {
    case 401:
    case 403:
      return "authentication failed (HTTP " + std::to_string(status) + ")" + at + ": " + msg +
             " (check OPENAI_API_KEY)";
    case 404:
      return "not found (HTTP 404)" + at + ": " + msg + " (is the model '" + model +
             "' served there, and is the base URL right?)";
    default: return "HTTP " + std::to_string(status) + at + ": " + msg;
  }
}

ErrorKind http_kind(long status) {
  if (status == 401 || status == 403) return ErrorKind::auth;
  if (status == 404) return ErrorKind::not_found;
  if (status == 429) return ErrorKind::rate_limited;
  if (status >= 500) return ErrorKind::server;
  return ErrorKind::bad_request;
}

// A 2xx attempt's answer; a Failure if it holds no usable answer.
std::variant<ChatResult, Failure> read_answer(Attempt& a, const std::string& url) {
  ChatResult r;
  Answer answer;
  if (a.sse) {
    a.events.finish();
    if (a.events.malformed())
      return Failure{ErrorKind::malformed, "malformed answer from " + url + ": " + *a.events.malformed()};
    if (a.events.server_error())
      return Failure{ErrorKind::server, "server error in the stream from " + url + ": " + *a.events.server_error()};
    if (!a.events.complete())
      return Failure{ErrorKind::network, "the stream from " + url + " ended before the answer was complete (" +
                                             std::to_string(a.events.answer().content.size()) + " chars received)"};
    answer = a.events.answer();
  } else {
    Completion c = parse_completion(a.body);
    if (c.malformed) return Failure{ErrorKind::malformed, "malformed answer from " + url + ": " + *c.malformed};
    if (c.server_error) return Failure{ErrorKind::server, "server error from " + url + ": " + *c.server_error};
    answer = std::move(*c.answer);
    if (answer.content.size() > a.max_content)
      return Failure{ErrorKind::too_long,
                     "answer from " + url + " too long for max_tokens " + std::to_string(a.options->max_tokens) + ": " +
                         std::to_string(answer.content.size()) + " bytes of answer text, past the bound of " +
                         std::to_string(a.max_content) + " (not retried)"};
  }
  r.content = std::move(answer.content);
  r.finish_reason = std::move(answer.finish_reason);
  r.model = std::move(answer.model);
  if (trim(r.content).empty())
    return Failure{ErrorKind::empty, "empty answer from " + url + " (finish_reason '" + r.finish_reason + "')"};
  return r;
}

}  // namespace

std::pair<std::size_t, std::size_t> answer_bound(const ClientOptions& o) {
  const std::size_t tokens = static_cast<std::size_t>(std::max(1, o.max_tokens));
  const std::size_t content = std::min(o.max_answer_bytes, o.bytes_per_token * tokens);
  return {content, 16 * content + (64u << 10)};
}

std::string base64_encode(const std::vector<std::uint8_t>& bytes) {
  // OpenSSL's EVP_EncodeBlock (libcrypto, already linked by libcurl): RFC 4648 with padding, no line breaks.
  std::string out(4 * ((bytes.size() + 2) / 3), '\0');
  const int n =
      EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), bytes.data(), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::function<void(double, std::size_t, bool)> stderr_progress() {
  return [last = -1.0](double t, std::size_t chars, bool done) mutable {
    if (!done && t - last < 0.2) return;
    last = t;
    std::fprintf(stderr, "\r[vlm] %.1f s, %zu chars%s", t, chars, done ? "\n" : "");
    std::fflush(stderr);
  };
}

ChatClient::ChatClient(ClientOptions options) : options_(std::move(options)) {
  while (!options_.base_url.empty() && options_.base_url.back() == '/') options_.base_url.pop_back();
  if (options_.base_url.empty()) throw std::invalid_argument("vlm client: base URL is empty");
  if (options_.deadline <= 0 || options_.connect_timeout <= 0)
    throw std::invalid_argument("vlm client: deadline and connect timeout must be > 0 s");
  if (options_.max_retries < 0) throw std::invalid_argument("vlm client: max_retries must be >= 0");
}

ChatResult ChatClient::complete(const std::vector<ChatMessage>& messages) const {
  global_init();
  const ClientOptions& o = options_;
  const std::string url = o.base_url + "/chat/completions";
  const std::string body = request_body(o, messages);
  const Clock::time_point t0 = Clock::now();
  std::vector<std::string> log;

  std::unique_ptr<curl_slist, SlistDeleter> headers;
  {
    curl_slist* h = curl_slist_append(nullptr, "Content-Type: application/json");
    h = curl_slist_append(h, o.stream ? "Accept: text/event-stream" : "Accept: application/json");
    if (!o.api_key.empty()) h = curl_slist_append(h, ("Authorization: Bearer " + o.api_key).c_str());
    headers.reset(h);
  }

  for (int attempt = 0;; ++attempt) {
    const double remaining = o.deadline - since(t0);
    std::unique_ptr<CURL, CurlDeleter> curl(curl_easy_init());
    if (!curl) throw VlmError(ErrorKind::network, "libcurl could not create a handle");
    Attempt a;
    a.options = &o;
    a.t0 = t0;
    std::tie(a.max_content, a.max_wire) = answer_bound(o);
    char errbuf[CURL_ERROR_SIZE] = {0};
    CURL* c = curl.get();
    curl_easy_setopt(c, CURLOPT_URL, url.c_str());
    curl_easy_setopt(c, CURLOPT_POST, 1L);
    curl_easy_setopt(c, CURLOPT_POSTFIELDS, body.c_str());
    curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(body.size()));
    curl_easy_setopt(c, CURLOPT_HTTPHEADER, headers.get());
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, on_body);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &a);
    curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(c, CURLOPT_HEADERDATA, &a);
    curl_easy_setopt(c, CURLOPT_ERRORBUFFER, errbuf);
    curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(c, CURLOPT_ACCEPT_ENCODING, "");
    const long total_ms = std::max(1L, std::lround(remaining * 1000.0));
    curl_easy_setopt(c, CURLOPT_TIMEOUT_MS, total_ms);
    curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT_MS, std::min(total_ms, std::lround(o.connect_timeout * 1000.0)));
    const CURLcode rc = curl_easy_perform(c);
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &a.status);

    std::variant<ChatResult, Failure> outcome = Failure{ErrorKind::network, ""};
    if (rc == CURLE_WRITE_ERROR && a.too_long) {
      outcome = Failure{ErrorKind::too_long, "answer from " + url + " too long for max_tokens " +
                                                 std::to_string(o.max_tokens) + ": " + *a.too_long +
                                                 "; stopped reading after " + secs(since(t0)) + " (not retried)"};
    } else if (rc == CURLE_WRITE_ERROR && a.events.malformed()) {
      outcome = Failure{ErrorKind::malformed, "malformed answer from " + url + ": " + *a.events.malformed()};
    } else if (rc == CURLE_OPERATION_TIMEDOUT && since(t0) >= o.deadline - 0.01) {
      throw VlmError(ErrorKind::deadline, "no complete answer from " + url + " within the deadline of " +
                                              secs(o.deadline) + " (" + std::to_string(attempt + 1) + " attempt(s), " +
                                              std::to_string(a.events.answer().content.size()) +
                                              " chars of the last one received)");
    } else if (rc != CURLE_OK) {
      const std::string why = std::string(curl_easy_strerror(rc)) + (errbuf[0] ? std::string(": ") + errbuf : "");
      const bool transient = rc == CURLE_COULDNT_CONNECT || rc == CURLE_RECV_ERROR || rc == CURLE_SEND_ERROR ||
                             rc == CURLE_GOT_NOTHING || rc == CURLE_PARTIAL_FILE || rc == CURLE_OPERATION_TIMEDOUT ||
                             rc == CURLE_SSL_CONNECT_ERROR;
      if (!transient) throw VlmError(ErrorKind::network, "cannot query " + url + ": " + why);
      outcome = Failure{ErrorKind::network, "connection to " + url + " failed: " + why};
    } else if (a.status < 200 || a.status >= 300) {
      outcome = Failure{http_kind(a.status), http_what(a.status, url, o.model, a.body), a.retry_after};
    } else {
      outcome = read_answer(a, url);
    }

    if (auto* r = std::get_if<ChatResult>(&outcome)) {
      r->attempts = attempt + 1;
      r->seconds = since(t0);
      r->retry_log = std::move(log);
      if (o.progress) o.progress(r->seconds, r->content.size(), true);
      return std::move(*r);
    }
    const Failure& f = std::get<Failure>(outcome);
    if (!f.retryable()) throw VlmError(f.kind, f.what);
    if (attempt >= o.max_retries)
      throw VlmError(f.kind, f.what + " (gave up after " + std::to_string(attempt + 1) + " attempts)");
    const double backoff = std::min(o.backoff_initial * std::pow(2.0, attempt), o.backoff_max);
    const double wait = f.retry_after >= 0 ? f.retry_after : backoff;
    if (since(t0) + wait >= o.deadline)
      throw VlmError(ErrorKind::deadline,
                     f.what + "; a retry after " + secs(wait) + " would pass the deadline of " + secs(o.deadline));
    log.push_back(f.what + "; retrying in " + secs(wait));
    if (o.notice) o.notice(log.back());
    if (o.wait)
      o.wait(wait);
    else
      std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  }
}

}  // namespace rekep::vlm
