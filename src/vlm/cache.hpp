// The query cache: one folder a query in the reference's layout (constraint_generation.py), so programs move
// between this project and the original code both ways:
//   query_img.png      the keypoint overlay sent to the VLM
//   prompt.txt         the filled prompt
//   output_raw.txt     the final answer
//   metadata.json      init_keypoint_positions (K×3, world, m), num_keypoints, num_stages, grasp_keypoints,
//                      release_keypoints (one entry a stage, -1 = none; bimanual: [left, right] pairs)
//   <group>_constraints.txt   the answer's functions grouped by name minus the last "_" token
//                      (stage2_path_constraint1 → stage2_path_constraints.txt; left_stage1_subgoal_...)
// and, ours: round{i}_output_raw.txt (every answer), round{i}_request.txt (each repair message, i ≥ 1) and
// query.json (instruction, model, server, every round's errors, attempts and timings).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rekep::vlm {

// PNG file bytes of an RGB image (CV_8UC3, RGB order; written as RGB, as the reference's cv2.imwrite(img[..., ::-1])).
// Throws std::invalid_argument for another type or an empty image.
std::vector<std::uint8_t> encode_png(const cv::Mat& rgb);

// What the reference reads from an answer besides the functions (its `_parse_other_metadata`): the first line
// `num_stages = N`, `grasp_keypoints = [...]`, `release_keypoints = [...]` (lists of ints, or of [left, right]
// pairs). Throws std::runtime_error naming what is missing or malformed, and the line.
struct AnswerMetadata {
  int num_stages = 0;
  nlohmann::json grasp_keypoints;    // array, one entry a stage
  nlohmann::json release_keypoints;  // array, one entry a stage
};
AnswerMetadata parse_answer_metadata(const std::string& answer);

// The answer's functions grouped as the reference does (a line starting with "def " opens a function, the last
// line starting with "    return " closes it); group name → file text (functions in order, a blank line after each).
std::map<std::string, std::string> constraint_groups(const std::string& answer);

// Writes `metadata.json` and the group files of a (validated) answer into `folder`.
void write_program_files(const std::filesystem::path& folder, const std::string& answer,
                         const Eigen::MatrixX3d& keypoints);

// Writes `text` to `path` (binary, exact bytes); throws std::runtime_error naming the path on failure.
void write_text(const std::filesystem::path& path, const std::string& text);

// A folder name as the reference makes it: "<YYYY-MM-DD_HH-MM-SS>_<instruction lower-cased, spaces → _>", local
// time; characters unsafe in file names become '_'.
std::string cache_folder_name(const std::string& instruction);

}  // namespace rekep::vlm
