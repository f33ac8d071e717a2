// Which keypoints a run registers. A program from a folder in the reference's layout brings its own
// (metadata.json init_keypoint_positions, world points of the scene it was asked about): they are used only
// when they belong to this scene (every one within `tolerance` of a surface of this scene as it is now, e.g. a
// folder written by `rekep query` or `rekep run --auto` here, at this seed); otherwise the task's annotated
// keypoints, which the program's indices then refer to. When the task annotates another number of keypoints
// than the folder holds, the folder's are snapped onto this scene's nearest surfaces (the only way the
// program's indices mean anything), and the notice says how far each moved.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "math/sampling.hpp"
#include "runner/folder_keypoints.hpp"
#include "sim/mujoco_env.hpp"

namespace rekep::runner {

struct KeypointChoice {
  enum Source { task, folder, folder_snapped } source = task;
  math::Points3 positions;              // K × 3, world, m: what the run registers
  std::vector<double> folder_distance;  // m, per folder keypoint: distance to this scene's nearest object surface
  std::string notice;                   // for the user when the folder's keypoints were ignored or snapped far
  static const char* name(Source s);    // "task", "folder", "folder_snapped"
};

// The choice for `env` as it is now (after reset). `folder`: folder_keypoints() of the program.
KeypointChoice choose_keypoints(sim::MujocoEnv& env, const std::optional<math::Points3>& folder,
                                double tolerance = 0.01);

}  // namespace rekep::runner
