// The ReKep constraint language: a VLM's answer (markdown with one ```python block, or bare code, or the
// reference's cached folder) parsed, checked and compiled into a Program of per-stage, per-arm sub-goal and
// path constraints, each a differentiable Tape. No Python is ever executed. Grammar: docs/language.md.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lang/tape.hpp"

namespace rekep::lang {

// One finding, located like a compiler's: file (answer or folder file), function ("" at module level),
// 1-based line and column, the message and the offending source line.
struct Diagnostic {
  std::string file;
  std::string function;
  int line = 0;
  int column = 0;
  std::string message;
  std::string source_line;
  bool warning = false;
  std::string format() const;  // "file:line:col: error: in function f: message\n    source line"
};

// Thrown on any error; what() lists every diagnostic, one per line, compiler style.
class LangError : public std::runtime_error {
 public:
  explicit LangError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diags_; }

 private:
  std::vector<Diagnostic> diags_;
};

struct Constraint {
  std::string name;       // as written, e.g. "stage2_path_constraint1", "left_stage1_subgoal_constraint1"
  std::string docstring;  // "" when none
  std::string source;     // the function's source text
  std::string file;       // where it came from
  int line = 0;           // 1-based line of its `def`
  Tape tape;              // compiled for Program::num_keypoints keypoints
};

// The constraints of one arm in one stage (stages are 0-based here; names are 1-based like the answer).
struct ArmStage {
  std::vector<Constraint> subgoal;  // must hold at the end of the stage (cost <= 0)
  std::vector<Constraint> path;     // must hold throughout the stage
  int grasp_keypoint = -1;          // keypoint grasped in this stage, -1 = none
  int release_keypoint = -1;        // keypoint released at the end of this stage, -1 = none
};

struct Program {
  int num_stages = 0;
  int num_arms = 1;                           // 1 single-arm, 2 bimanual (arm 0 = left, arm 1 = right)
  int num_keypoints = 0;                      // K the tapes were compiled for
  int num_keypoints_used = 0;                 // max keypoint index referenced + 1 (for validation against proposals)
  std::vector<std::vector<ArmStage>> stages;  // [stage][arm]
  std::vector<std::string> comments;          // the explanation comments, in order, without '#'
  std::vector<Diagnostic> warnings;           // e.g. `if` statements compiled as selects

  const ArmStage& at(int stage, int arm = 0) const { return stages.at(stage).at(arm); }
  std::size_t workspace_size() const;          // enough for every tape
  std::vector<const Constraint*> all() const;  // every constraint, stage by stage, arm by arm, sub-goal first
};

// Compile an answer text. `keypoints` = K proposed keypoints: every index is checked against it and the tapes
// take K rows; without it K is inferred as the highest index used + 1. `file` names the text in diagnostics.
Program parse_answer(std::string_view text, std::optional<int> keypoints = std::nullopt,
                     const std::string& file = "answer");

// Load the reference's cached folder: metadata.json (num_stages, num_keypoints, grasp_keypoints,
// release_keypoints) + stage{k}_{subgoal|path}_constraints.txt; bimanual: left_/right_stage{k}_... files and
// [left, right] pairs in the grasp/release lists. K defaults to metadata's num_keypoints.
Program load_folder(const std::string& folder, std::optional<int> keypoints = std::nullopt);

// The same from the folder's files in memory, by file name (metadata.json and the constraint files; other names
// are ignored); `folder` prefixes the names in diagnostics. load_folder reads them and calls this.
using FolderFiles = std::map<std::string, std::string>;
Program parse_folder(const FolderFiles& files, const std::string& folder, std::optional<int> keypoints = std::nullopt);

// A file or folder path: folders go to load_folder, files to parse_answer; "-" reads stdin.
Program load_program(const std::string& path, std::optional<int> keypoints = std::nullopt);

}  // namespace rekep::lang
