// Synthetic table-top scenes shared by the perception tests: analytic primitives with known geometry.
#pragma once

#include <cmath>

#include "perception/synthetic_scene.hpp"

namespace rekep::perception::test {

inline constexpr int kTable = 1, kPen = 2, kHolder = 3, kBlock = 4, kArm = 9;

inline Primitive make(Primitive::Shape shape, int object, const Eigen::Vector3d& at, const Eigen::Vector3d& size,
                      cv::Vec3b colour, const Eigen::AngleAxisd& rot = Eigen::AngleAxisd(0, Eigen::Vector3d::UnitZ())) {
  Primitive p;
  p.shape = shape;
  p.object = object;
  p.world_from_local = Eigen::Translation3d(at) * rot;
  p.size = size;
  p.colour = colour;
  return p;
}

// The reference's pen task in spirit: a table top at z = 0.70, a pen lying along y, an upright pen holder, a
// block; optionally a robot "arm" box hovering over the table.
inline SyntheticScene tabletop(bool with_arm) {
  using S = Primitive::Shape;
  SyntheticScene s;
  s.primitives.push_back(make(S::box, kTable, {-0.2, 0.0, 0.68}, {0.45, 0.85, 0.02}, {150, 110, 70}));
  s.primitives.push_back(make(S::cylinder, kPen, {-0.3, -0.15, 0.712}, {0.012, 0, 0.08}, {40, 60, 200},
                              Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())));
  s.primitives.push_back(make(S::cylinder, kHolder, {-0.3, 0.15, 0.75}, {0.045, 0, 0.05}, {60, 170, 80}));
  s.primitives.push_back(make(S::box, kBlock, {-0.12, 0.0, 0.73}, {0.03, 0.05, 0.03}, {200, 50, 50},
                              Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())));
  if (with_arm) s.primitives.push_back(make(S::box, kArm, {-0.05, -0.3, 0.92}, {0.04, 0.04, 0.12}, {90, 90, 90}));
  return s;
}

// Two cameras as in a table-top rig: one above and in front (the VLM camera), one from the side.
inline Eigen::Isometry3d front_camera() { return look_at({0.35, 0.0, 1.35}, {-0.25, 0.0, 0.70}); }
inline Eigen::Isometry3d side_camera() { return look_at({-0.25, 0.75, 1.25}, {-0.25, 0.0, 0.72}); }

}  // namespace rekep::perception::test
