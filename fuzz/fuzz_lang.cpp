// libFuzzer target for the constraint language: any bytes are parsed, checked and compiled as an answer
// (K = 8); what compiles is evaluated with its gradient. It must never crash, hang, leak or trip UBSan:
// bad input ends in a LangError, and evaluation turns anything into numbers (NaN included).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "lang/program.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const rekep::lang::Program p = rekep::lang::parse_answer(text, 8, "fuzz");
    rekep::lang::Workspace ws(p.workspace_size());
    std::vector<double> x(3 + 3 * 8), g(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.1 * static_cast<double>(i % 7) - 0.3;
    const std::vector<char> held{1, 0, 1, 0, 1, 0, 1, 0};
    for (const rekep::lang::Constraint* c : p.all()) {
      c->tape.value(x.data(), x.data() + 3, held, ws);
      c->tape.gradient(x.data(), x.data() + 3, held, ws, g.data(), g.data() + 3);
    }
  } catch (const rekep::lang::LangError&) {
  }
  return 0;
}
