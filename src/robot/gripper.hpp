// Collision points of the gripper for the solvers' collision cost: a fixed point set sampled on the collision
// primitives (boxes, cylinders, capsules) of the hand and both fingers, in the EE frame. The sim (or any caller)
// maps them to the world with the EE pose and appends the held object's points.
#pragma once

#include <Eigen/Core>
#include <string>

#include "robot/mjcf.hpp"

namespace rekep::robot {

struct GripperPoints {
  Eigen::Matrix3Xd points;  // m, EE frame (+x approach, +y closing axis), one column a point
  Eigen::VectorXi geom;     // per point: geom id in the arm's full model (arms_mjcf, one arm, no prefix)
};

// Points on the surfaces of the hand's and fingers' collision geoms at gripper `opening` (m, 0..0.08), about
// `spacing` m apart (0.025 gives 115 points, 0.02 gives 193). Throws ModelError for a bad arm file, std::invalid_argument for an
// opening outside 0..0.08 or a spacing ≤ 0.
GripperPoints gripper_collision_points(double opening = 0.08, double spacing = 0.025,
                                       const std::string& arm_file = panda_arm_file());

}  // namespace rekep::robot
