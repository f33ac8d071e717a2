#include "vlm/validate.hpp"

#include <stdexcept>

#include "lang/program.hpp"

namespace rekep::vlm {

Validator lang_validator(int num_keypoints, int num_arms) {
  if (num_keypoints < 1) throw std::invalid_argument("lang_validator: num_keypoints must be >= 1");
  if (num_arms != 1 && num_arms != 2) throw std::invalid_argument("lang_validator: num_arms must be 1 or 2");
  return [num_keypoints, num_arms](const std::string& answer) -> std::vector<std::string> {
    try {
      const lang::Program p = lang::parse_answer(answer, num_keypoints, "answer");
      if (p.num_arms != num_arms)
        return {"module level: the answer is written for a " +
                std::string(p.num_arms == 2 ? "bimanual" : "single-arm") + " robot (" +
                (p.num_arms == 2 ? "left_/right_stageN_..." : "stageN_...") + " functions) but this robot has " +
                std::to_string(num_arms) + " arm(s)"};
      return {};
    } catch (const lang::LangError& e) {
      std::vector<std::string> errors;
      for (const lang::Diagnostic& d : e.diagnostics())
        if (!d.warning) errors.push_back(d.format());
      if (errors.empty()) errors.push_back(e.what());
      return errors;
    }
  };
}

}  // namespace rekep::vlm
