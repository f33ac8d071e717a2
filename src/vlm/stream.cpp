#include "vlm/stream.hpp"

#include <nlohmann/json.hpp>

namespace rekep::vlm {

using nlohmann::json;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string excerpt(const std::string& s, std::size_t n) { return s.size() <= n ? s : s.substr(0, n) + "..."; }

std::string server_message(const std::string& body) {
  const json j = json::parse(body, nullptr, false);
  if (!j.is_discarded() && j.is_object() && j.contains("error")) {
    const json& e = j["error"];
    if (e.is_string()) return e.get<std::string>();
    if (e.is_object() && e.contains("message") && e["message"].is_string()) return e["message"].get<std::string>();
  }
  return excerpt(trim(body));
}

void EventStream::dispatch() {
  if (event_data_.empty()) return;
  std::string data;
  data.swap(event_data_);
  if (!data.empty() && data.back() == '\n') data.pop_back();
  if (trim(data) == "[DONE]") {
    done_ = true;
    return;
  }
  const json j = json::parse(data, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    malformed_ = "stream event is not JSON: " + excerpt(data);
    return;
  }
  if (j.contains("error")) {
    server_error_ = server_message(data);
    return;
  }
  if (j.contains("model") && j["model"].is_string()) answer_.model = j["model"].get<std::string>();
  if (!j.contains("choices") || !j["choices"].is_array()) {
    malformed_ = "stream event without 'choices': " + excerpt(data);
    return;
  }
  if (j["choices"].empty()) return;  // e.g. the usage-only last chunk
  const json& c = j["choices"][0];
  if (!c.is_object()) {
    malformed_ = "stream event whose choices[0] is not an object: " + excerpt(data);
    return;
  }
  if (c.contains("delta") && c["delta"].is_object() && c["delta"].contains("content") &&
      c["delta"]["content"].is_string())
    answer_.content += c["delta"]["content"].get<std::string>();
  if (c.contains("finish_reason") && c["finish_reason"].is_string())
    answer_.finish_reason = c["finish_reason"].get<std::string>();
}

void EventStream::feed(std::string_view bytes) {
  line_buffer_.append(bytes);
  std::size_t start = 0, nl;
  while (!malformed_ && (nl = line_buffer_.find('\n', start)) != std::string::npos) {
    std::string line = line_buffer_.substr(start, nl - start);
    start = nl + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      dispatch();
    } else if (line.rfind("data:", 0) == 0) {
      std::size_t k = 5;
      if (k < line.size() && line[k] == ' ') ++k;
      event_data_ += line.substr(k) + "\n";
    }  // comments (":"), "event:", "id:", "retry:" carry nothing we need
  }
  line_buffer_.erase(0, start);
}

void EventStream::finish() {
  if (!line_buffer_.empty()) feed("\n");
  if (!malformed_) dispatch();
}

Completion parse_completion(const std::string& body) {
  Completion out;
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    out.malformed = "not JSON: " + excerpt(body);
    return out;
  }
  if (j.contains("error")) {
    out.server_error = server_message(body);
    return out;
  }
  const json* c = nullptr;
  if (j.contains("choices") && j["choices"].is_array() && !j["choices"].empty()) c = &j["choices"][0];
  if (!c || !c->is_object() || !c->contains("message") || !(*c)["message"].is_object()) {
    out.malformed = "no choices[0].message in " + excerpt(body);
    return out;
  }
  Answer a;
  const json& m = (*c)["message"];
  if (m.contains("content") && m["content"].is_string()) a.content = m["content"].get<std::string>();
  if (c->contains("finish_reason") && (*c)["finish_reason"].is_string())
    a.finish_reason = (*c)["finish_reason"].get<std::string>();
  if (j.contains("model") && j["model"].is_string()) a.model = j["model"].get<std::string>();
  out.answer = std::move(a);
  return out;
}

}  // namespace rekep::vlm
