// Shared by the robot tests.
#pragma once

#include <random>

#include "robot/kinematics.hpp"

namespace rekep::robot {

// Joints drawn uniformly within the arm's limits.
inline Joints random_joints(const PandaModel& arm, std::mt19937& rng) {
  Joints q;
  for (int j = 0; j < kArmDof; ++j) q[j] = std::uniform_real_distribution<double>(arm.lower()[j], arm.upper()[j])(rng);
  return q;
}

}  // namespace rekep::robot
