// The language checks (lang::parse_answer) as the generator's Validator.
#pragma once

#include "vlm/generator.hpp"

namespace rekep::vlm {

// Errors of an answer, compiler style ("answer:12:5: error: in stage2_path_constraint1: ...  | source line"):
// everything lang rejects (syntax, unsupported constructs, stage/name/grasp-list checks, keypoint indices
// against the `num_keypoints` proposed), plus an answer written for another arm count than `num_arms`.
// Warnings are not errors.
Validator lang_validator(int num_keypoints, int num_arms);

}  // namespace rekep::vlm
