// Constraint generation (paper A.6, reference constraint_generation.py): from the task instruction and the
// keypoint overlay to a validated program on disk. One user message (prompt + overlay PNG); the answer goes
// through the language checks; an invalid answer gets up to `repair_rounds` follow-up messages quoting the errors.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vlm/client.hpp"
#include "vlm/config.hpp"

namespace rekep::vlm {

// Checks an answer; returns its errors, one a string ("function f, line 3: what is wrong"), empty = valid.
using Validator = std::function<std::vector<std::string>(const std::string& answer)>;

struct Query {
  std::string instruction;     // the task, without the "(single-arm)"/"(bimanual)" prefix
  cv::Mat overlay;             // CV_8UC3 RGB, the camera image with the numbered keypoints drawn
  Eigen::MatrixX3d keypoints;  // K×3, world frame, m: the proposed keypoints (metadata init_keypoint_positions)
  int num_arms = 1;            // 1 single-arm, 2 bimanual: picks the template and the prefix
};

// One exchange with the VLM: round 0 is the query, round i ≥ 1 the i-th repair.
struct Round {
  std::string request;              // text sent (the prompt in round 0, the repair message after)
  std::string answer;               // the VLM's answer
  std::vector<std::string> errors;  // the checks' findings on it (empty = valid)
  int attempts = 0;                 // HTTP requests of this round (retries included)
  double seconds = 0.0;             // wall time of this round
  std::string finish_reason;
};

struct Generation {
  std::filesystem::path folder;  // the cache folder written
  std::string prompt;            // the filled prompt
  std::string answer;            // the last answer (the valid one when `valid`)
  bool valid = false;
  std::vector<Round> rounds;
};

class ConstraintGenerator {
 public:
  // `validate` must be set; `client` carries the server, model and timeouts.
  ConstraintGenerator(GeneratorConfig config, ChatClient client, Validator validate);

  // Queries, checks and repairs, and writes the cache folder `folder` (created; existing files replaced).
  // A program that is still invalid after the repair rounds is recorded without metadata.json and constraint
  // files, and returned with valid = false. Throws VlmError when the server fails (the folder then holds what
  // was recorded so far), std::invalid_argument for a bad query.
  Generation generate(const Query& query, const std::filesystem::path& folder) const;

 private:
  GeneratorConfig config_;
  ChatClient client_;
  Validator validate_;
};

// Client settings from the config and the environment: OPENAI_API_KEY (required: VlmError(auth) saying it is
// unset otherwise) and OPENAI_BASE_URL (overrides config.base_url when set and non-empty).
ClientOptions client_options(const GeneratorConfig& config);

}  // namespace rekep::vlm
