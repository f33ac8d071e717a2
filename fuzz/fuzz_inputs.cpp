// libFuzzer target for `rekep check --inputs` JSON: parsed with K taken from the first input, and with K = 4.
// It must never crash, hang, leak or trip UBSan: bad input ends in std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "lang/inputs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (int k0 : {0, 4}) {
    int k = k0;
    try {
      for (const auto& in : rekep::lang::parse_inputs(text, "fuzz", &k))
        if (in.end_effector.size() != 3 || in.keypoints.size() != 3 * static_cast<std::size_t>(k)) __builtin_trap();
    } catch (const std::invalid_argument&) {
    }
  }
  return 0;
}
