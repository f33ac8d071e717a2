// What a chat-completions server sends back, read without any I/O: the server-sent events of a streamed answer,
// and the JSON of a whole one. The client (client.cpp) feeds them the bytes libcurl hands it; the fuzz targets
// feed them anything. Neither throws: a body that is not the protocol's is reported, with an excerpt of it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace rekep::vlm {

struct Answer {
  std::string content;        // the answer text
  std::string finish_reason;  // "stop", "length", ... (empty if the server sent none)
  std::string model;          // as reported by the server (empty if none)
};

// Server-sent events (https://html.spec.whatwg.org/multipage/server-sent-events.html) of a streamed chat
// completion, fed in pieces of any size: each event's `data:` lines are one JSON chunk whose
// choices[0].delta.content extends the answer; `data: [DONE]` ends it.
class EventStream {
 public:
  // Reads `bytes`; stops reading at the first event that is not the protocol's (malformed() says why).
  void feed(std::string_view bytes);
  // The body ended: dispatches a last event left without its blank line.
  void finish();

  const Answer& answer() const { return answer_; }
  bool done() const { return done_; }  // saw "data: [DONE]"
  // Complete: [DONE] or a finish_reason arrived (a stream cut before either is a dropped connection).
  bool complete() const { return done_ || !answer_.finish_reason.empty(); }
  const std::optional<std::string>& malformed() const { return malformed_; }        // why, with an excerpt
  const std::optional<std::string>& server_error() const { return server_error_; }  // an {"error": ...} event

 private:
  void dispatch();
  Answer answer_;
  std::string line_buffer_, event_data_;
  bool done_ = false;
  std::optional<std::string> malformed_, server_error_;
};

// A whole (non-streamed) completion's body: the answer, or why there is none (exactly one is set).
struct Completion {
  std::optional<Answer> answer;
  std::optional<std::string> malformed;     // not the protocol's JSON: why, with an excerpt
  std::optional<std::string> server_error;  // {"error": ...}: the server's message
};
Completion parse_completion(const std::string& body);

// The server's own explanation in an error body ({"error": {"message": ...}} or {"error": "..."}), else an
// excerpt of the body.
std::string server_message(const std::string& body);

// s without spaces, tabs, CRs and LFs at either end.
std::string trim(const std::string& s);
// At most n bytes of s, "..." after a cut.
std::string excerpt(const std::string& s, std::size_t n = 300);

}  // namespace rekep::vlm
