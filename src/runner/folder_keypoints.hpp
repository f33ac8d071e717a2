// The keypoints a program folder in the reference's layout brings: metadata.json's init_keypoint_positions
// (world points of the scene it was asked about). runner/keypoints.hpp decides whether a run uses them.
#pragma once

#include <optional>
#include <string>

#include "math/sampling.hpp"

namespace rekep::runner {

// A folder's init_keypoint_positions (K × 3, world, m); none for an answer file or a folder without them.
// Throws std::invalid_argument naming metadata.json when it is not JSON or the rows are not 3 numbers.
std::optional<math::Points3> folder_keypoints(const std::string& program);

// The same from metadata.json's text; `source` names it in errors.
std::optional<math::Points3> parse_init_keypoints(const std::string& json_text, const std::string& source);

}  // namespace rekep::runner
