// A client of the OpenAI chat-completions protocol (POST {base_url}/chat/completions) over libcurl: works with
// OpenAI and with compatible servers (vLLM, Ollama, LM Studio, llama.cpp server, gateways). Streaming (server-sent
// events) or not; connect timeout and an overall deadline; retries with exponential backoff on 429, 5xx and
// dropped or refused connections, honouring Retry-After. The API key is sent in the Authorization header only and
// never appears in messages or logs.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rekep::vlm {

// What went wrong with a query; `retryable` kinds are retried inside `ChatClient::complete` until the deadline.
enum class ErrorKind {
  auth,          // HTTP 401/403: key missing, wrong or not allowed
  not_found,     // HTTP 404: unknown model or wrong base URL
  bad_request,   // other HTTP 4xx (not 429)
  rate_limited,  // HTTP 429 (retryable)
  server,        // HTTP 5xx (retryable)
  network,       // connection refused, reset or dropped mid-answer (retryable)
  deadline,      // the overall deadline passed
  malformed,     // the body is not the protocol's JSON
  empty,         // the server answered with no text
  too_long,      // the answer passed the bound for max_tokens (ClientOptions::answer_bound); not retried
};

class VlmError : public std::runtime_error {
 public:
  VlmError(ErrorKind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

struct ChatMessage {
  std::string role;  // "user", "assistant" or "system"
  std::string text;
  std::vector<std::uint8_t> png;  // optional image, PNG file bytes, sent as a base64 data URL after the text
};

struct ClientOptions {
  std::string base_url = "https://api.openai.com/v1";  // without the trailing /chat/completions
  std::string api_key;  // sent as "Authorization: Bearer"; may be empty for servers without auth
  std::string model = "gpt-4o";
  double temperature = 0.0;
  int max_tokens = 2048;
  // The answer is read up to a bound, so a server that streams without end costs one bounded attempt, not the
  // whole deadline: at most min(max_answer_bytes, bytes_per_token × max_tokens) bytes of answer text, and at most
  // 16 × that (plus 64 KiB) bytes on the wire (a streamed token costs ~200 bytes of event JSON). Passing either
  // ends the query with ErrorKind::too_long; it is not retried (the same server would do it again).
  std::size_t max_answer_bytes = 1 << 20;  // the language's limit on an answer (lang::kMaxSourceBytes)
  std::size_t bytes_per_token = 32;        // generous: English and code run 3–5 bytes a token
  bool stream = true;
  double connect_timeout = 10.0;  // s, per attempt
  double deadline = 300.0;        // s, all attempts and waits together
  int max_retries = 4;            // extra attempts after the first
  double backoff_initial = 1.0;   // s, doubled each retry, capped by backoff_max
  double backoff_max = 30.0;      // s
  // Called while an answer arrives (seconds since the query began, characters so far) and once at the end with
  // done = true; empty = silent.
  std::function<void(double seconds, std::size_t chars, bool done)> progress;
  // Told one line a failed attempt (what failed, how long until the next); empty = silent.
  std::function<void(const std::string& line)> notice;
  // Waits between attempts (seconds); empty = sleep. Tests record the waits instead of sleeping.
  std::function<void(double seconds)> wait;
};

struct ChatResult {
  std::string content;                 // the answer text
  std::string finish_reason;           // "stop", "length", ... (empty if the server sent none)
  std::string model;                   // as reported by the server
  int attempts = 0;                    // HTTP requests made (1 = no retry)
  double seconds = 0.0;                // wall time of the whole call, waits included
  std::vector<std::string> retry_log;  // one line a failed attempt: what failed and how long we waited
};

// The bounds above for `o`: {answer text bytes, bytes on the wire}.
std::pair<std::size_t, std::size_t> answer_bound(const ClientOptions& o);

class ChatClient {
 public:
  explicit ChatClient(ClientOptions options);
  // One chat completion of `messages`. Throws VlmError on failure (after retries where the kind allows).
  ChatResult complete(const std::vector<ChatMessage>& messages) const;
  const ClientOptions& options() const { return options_; }

 private:
  ClientOptions options_;
};

// Standard base64 (RFC 4648, with padding) of bytes, as used in data URLs.
std::string base64_encode(const std::vector<std::uint8_t>& bytes);
// Prints a progress line on stderr ("\r[vlm] 3.2 s, 812 chars"), at most every 0.2 s.
std::function<void(double, std::size_t, bool)> stderr_progress();

}  // namespace rekep::vlm
