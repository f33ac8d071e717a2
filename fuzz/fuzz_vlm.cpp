// libFuzzer target for what a chat-completions server sends and what the project reads from an answer: the
// input is fed to the server-sent-events reader in two pieces (cut where its first byte says), read as a whole
// completion's JSON, and given to the answer extractor (the reference's metadata lines, its function groups).
// It must never crash, hang, leak or trip UBSan: bad input is reported (EventStream::malformed,
// Completion::malformed) or ends in std::runtime_error.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "vlm/cache.hpp"
#include "vlm/stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rekep::vlm::EventStream events;
  const std::size_t cut = size ? data[0] % (size + 1) : 0;
  events.feed(std::string_view(text).substr(0, cut));
  events.feed(std::string_view(text).substr(cut));
  events.finish();
  const rekep::vlm::Completion c = rekep::vlm::parse_completion(text);
  if (c.answer.has_value() + c.malformed.has_value() + c.server_error.has_value() != 1) __builtin_trap();
  try {
    rekep::vlm::parse_answer_metadata(text);
  } catch (const std::runtime_error&) {
  }
  rekep::vlm::constraint_groups(text);
  return 0;
}
