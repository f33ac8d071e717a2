// Exact signed distances and closest surface points of MuJoCo's primitive geoms (sphere, capsule, cylinder,
// box): the ground truth behind the simulator's ESDF, keypoint snapping and assisted grasping (src/sim), and the
// synthetic scenes perception is measured on (perception/synthetic_scene.hpp). No Debian library
// offers these for MuJoCo 2.2.2 (it has no mj_geomDistance), so they are written here.
// Sign convention of scene::Esdf: POSITIVE INSIDE, negative outside, metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace rekep::scene {

enum class Shape { sphere, capsule, cylinder, box };

struct Primitive {
  Shape shape = Shape::sphere;
  // MuJoCo geom_size semantics, metres: sphere (r), capsule (r, half-length of the segment along local z),
  // cylinder (r, half-height along local z), box (half-sizes x, y, z).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_R = Eigen::Matrix3d::Identity();  // geom frame → world rotation
  Eigen::Vector3d world_t = Eigen::Vector3d::Zero();      // geom centre in world, m

  // Radius of a sphere about world_t that contains the shape, m.
  double bounding_radius() const;
};

// Signed distance of world point p to the primitive's surface (positive inside), m.
double signed_distance(const Primitive& g, const Eigen::Vector3d& p);
// The point of the primitive's surface nearest to world point p (inside or outside), world frame.
Eigen::Vector3d closest_surface_point(const Primitive& g, const Eigen::Vector3d& p);
// Union of primitives: max of the signed distances (exact outside all of them); -inf for an empty set.
// Skips a primitive whose bounding sphere cannot beat the current best, so it is cheap for far geoms.
double union_signed_distance(const std::vector<Primitive>& gs, const Eigen::Vector3d& p);
// `count` points spread over the primitive's surface (Fibonacci sphere projected onto it), world frame.
std::vector<Eigen::Vector3d> surface_samples(const Primitive& g, int count);

}  // namespace rekep::scene
