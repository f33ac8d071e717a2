// The prompt: a template text with an {instruction} placeholder (prompts/*.txt, compiled in; or the user's file),
// filled with the task instruction prefixed "(single-arm)" or "(bimanual)" as the paper does.
#pragma once

#include <string>
#include <vector>

#include "vlm/config.hpp"

namespace rekep::vlm {

// Built-in templates (prompts/ of the source tree, compiled in):
//   reference style: prompts/reference_single_arm.txt or prompts/reference_bimanual.txt, by arm count;
//   paper style:     prompts/paper.txt (appendix A.6: one text for both arm counts).
std::string builtin_template(PromptStyle style, int num_arms);

// The template a config asks for: the file `config.prompt_template` if set, else the built-in one. Throws
// std::runtime_error naming the file if it cannot be read or has no {instruction}.
std::string load_template(const GeneratorConfig& config, int num_arms);

// The template with every {instruction} replaced by "(single-arm) <instruction>" (1 arm) or
// "(bimanual) <instruction>" (2 arms). Throws std::invalid_argument for another arm count or an empty instruction.
std::string build_prompt(const std::string& prompt_template, const std::string& instruction, int num_arms);

// The follow-up message of a repair round: quotes each error (function, line, what is wrong) and asks for a
// corrected complete answer in the same format.
std::string repair_message(const std::vector<std::string>& errors);

}  // namespace rekep::vlm
