// A chat-completions server on loopback (cpp-httplib), scripted per request, recording what it received.
// Include it after any Eigen header: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's.
#pragma once

#include <httplib.h>

#include <openssl/evp.h>

#include <algorithm>
#include <cstdint>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

namespace rekep::vlm::testing {

// What the server saw of one request.
struct Seen {
  nlohmann::json body;        // parsed JSON body (null if it was not JSON)
  std::string authorization;  // the Authorization header
  std::string path;
};

class FakeServer {
 public:
  // handler(n, request, response): n = 0-based index of the request.
  using Handler = std::function<void(int n, const httplib::Request&, httplib::Response&)>;

  explicit FakeServer(Handler handler) : handler_(std::move(handler)) {
    server_.Post(R"(/v1/chat/completions)", [this](const httplib::Request& req, httplib::Response& res) {
      int n;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        n = static_cast<int>(seen_.size());
        seen_.push_back(
            {nlohmann::json::parse(req.body, nullptr, false), req.get_header_value("Authorization"), req.path});
      }
      handler_(n, req, res);
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // stop() is a no-op before the loop runs, and the destructor would then wait forever: wait for it (≤ 5 s).
    for (int i = 0; i < 5000 && !server_.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~FakeServer() {
    release();
    server_.stop();
    thread_.join();
  }

  std::string base_url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }
  int port() const { return port_; }
  std::vector<Seen> seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }

  // For a handler that must stall: blocks until the server shuts down (at most `limit`).
  void stall(std::chrono::seconds limit) {
    std::unique_lock<std::mutex> lock(mutex_);
    released_cv_.wait_for(lock, limit, [this] { return released_; });
  }

 private:
  void release() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      released_ = true;
    }
    released_cv_.notify_all();
  }

  Handler handler_;
  httplib::Server server_;
  std::thread thread_;
  int port_ = 0;
  mutable std::mutex mutex_;
  std::vector<Seen> seen_;
  std::condition_variable released_cv_;
  bool released_ = false;
};

// A whole (non-streamed) chat completion carrying `content`.
inline std::string completion_json(const std::string& content, const std::string& model = "gpt-4o") {
  nlohmann::json j = {
      {"id", "chatcmpl-test"},
      {"object", "chat.completion"},
      {"model", model},
      {"choices",
       {{{"index", 0}, {"message", {{"role", "assistant"}, {"content", content}}}, {"finish_reason", "stop"}}}}};
  return j.dump();
}

// The server-sent events of a streamed completion of `content`, in pieces of about `piece` bytes (never
// splitting a UTF-8 character: JSON strings hold whole characters).
inline std::vector<std::string> completion_events(const std::string& content, std::size_t piece = 7) {
  std::vector<std::string> events;
  auto chunk = [](const nlohmann::json& delta, const nlohmann::json& finish) {
    nlohmann::json j = {{"id", "chatcmpl-test"},
                        {"object", "chat.completion.chunk"},
                        {"model", "gpt-4o"},
                        {"choices", {{{"index", 0}, {"delta", delta}, {"finish_reason", finish}}}}};
    return "data: " + j.dump() + "\n\n";
  };
  events.push_back(chunk({{"role", "assistant"}, {"content", ""}}, nullptr));
  events.push_back(": keep-alive comment\n\n");
  for (std::size_t i = 0, next; i < content.size(); i = next) {
    next = std::min(content.size(), i + piece);
    while (next < content.size() && (static_cast<unsigned char>(content[next]) & 0xC0) == 0x80) ++next;
    events.push_back(chunk({{"content", content.substr(i, next - i)}}, nullptr));
  }
  events.push_back(chunk(nlohmann::json::object(), "stop"));
  events.push_back("data: [DONE]\n\n");
  return events;
}

// Streams `events`, each written in writes of `write_bytes` bytes (0 = whole events) so that lines and UTF-8
// characters arrive split; with `drop_after` >= 0, the connection is cut after that many events.
inline void stream_events(httplib::Response& res, std::vector<std::string> events, int drop_after = -1,
                          std::size_t write_bytes = 0) {
  res.set_chunked_content_provider("text/event-stream",
                                   [events, drop_after, write_bytes](std::size_t, httplib::DataSink& sink) {
                                     for (std::size_t i = 0; i < events.size(); ++i) {
                                       if (drop_after >= 0 && static_cast<int>(i) == drop_after)
                                         return false;  // abort: the client sees a cut
                                       const std::size_t step = write_bytes ? write_bytes : events[i].size();
                                       for (std::size_t k = 0; k < events[i].size(); k += step)
                                         if (!sink.write(events[i].data() + k, std::min(step, events[i].size() - k)))
                                           return false;
                                     }
                                     sink.done();
                                     return true;
                                   });
}

// Decodes a base64 string (a data URL's payload) to bytes; empty on malformed input.
inline std::vector<std::uint8_t> decode_base64(const std::string& s) {
  std::vector<std::uint8_t> out(s.size() / 4 * 3 + 3);
  const int n =
      EVP_DecodeBlock(out.data(), reinterpret_cast<const unsigned char*>(s.data()), static_cast<int>(s.size()));
  if (n < 0) return {};
  std::size_t pad = 0;
  for (std::size_t i = s.size(); i > 0 && s[i - 1] == '='; --i) ++pad;
  out.resize(static_cast<std::size_t>(n) - pad);
  return out;
}

inline std::string error_json(const std::string& message, const std::string& code) {
  return nlohmann::json{{"error", {{"message", message}, {"type", "invalid_request_error"}, {"code", code}}}}.dump();
}

}  // namespace rekep::vlm::testing
