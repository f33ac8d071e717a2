// Points at which to evaluate a program's constraints (`rekep check --inputs FILE`): a JSON array of
// {"end_effector": [x, y, z], "keypoints": [[x, y, z], ...]} objects, metres, world frame.
#pragma once

#include <string>
#include <vector>

namespace rekep::lang {

struct ConstraintInput {
  std::vector<double> end_effector;  // 3
  std::vector<double> keypoints;     // 3K, row-major
};

// Parses `json_text`; `source` names it in errors. `*keypoints` = K: 0 to take it from the first input (then
// set), else every input must have K rows. Throws std::invalid_argument naming the source, the input's index
// and the field that is wrong.
std::vector<ConstraintInput> parse_inputs(const std::string& json_text, const std::string& source, int* keypoints);

}  // namespace rekep::lang
