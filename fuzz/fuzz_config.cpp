// libFuzzer target for --config YAML: loaded over the defaults (every part's settings, their ranges and
// choices); what loads is dumped and loaded again, and must come back the same (config.hpp's promise).
// It must never crash, hang, leak or trip UBSan: bad input ends in a ConfigError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const rekep::Config c = rekep::config::load_yaml(text, "fuzz");
    const std::string dumped = rekep::config::dump_yaml(c);
    if (rekep::config::dump_yaml(rekep::config::load_yaml(dumped, "fuzz-dump")) != dumped) __builtin_trap();
  } catch (const rekep::config::ConfigError&) {
  }
  return 0;
}
