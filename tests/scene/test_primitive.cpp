// Signed distances and closest points of the primitives against independent references: the closest point must
// lie on the surface (its own distance 0), at |sdf| from the query, and brute-force surface sampling must not
// find anything nearer.
#include <gtest/gtest.h>

#include <random>

#include "scene/primitive.hpp"

namespace rekep::scene {
namespace {

Primitive make(Shape s, Eigen::Vector3d size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Primitive p;
  p.shape = s;
  p.size = size;
  p.world_R = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  p.world_t = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

std::vector<Primitive> shapes() {
  return {make(Shape::sphere, {0.3, 0, 0}, 1), make(Shape::capsule, {0.1, 0.25, 0}, 2),
          make(Shape::cylinder, {0.2, 0.15, 0}, 3), make(Shape::box, {0.1, 0.2, 0.3}, 4)};
}

TEST(Geometry, KnownValues) {
  Primitive box;
  box.shape = Shape::box;
  box.size = {0.1, 0.2, 0.3};
  EXPECT_NEAR(signed_distance(box, {0, 0, 0}), 0.1, 1e-12);  // deepest: the nearest face is x
  EXPECT_NEAR(signed_distance(box, {0.4, 0, 0}), -0.3, 1e-12);
  EXPECT_NEAR(signed_distance(box, {0.4, 0.6, 0}), -0.5, 1e-12);  // corner region: 3-4-5
  Primitive cyl;
  cyl.shape = Shape::cylinder;
  cyl.size = {0.05, 0.1, 0};
  EXPECT_NEAR(signed_distance(cyl, {0, 0, 0.15}), -0.05, 1e-12);
  EXPECT_NEAR(signed_distance(cyl, {0.08, 0, 0.14}), -0.05, 1e-12);
  EXPECT_NEAR(signed_distance(cyl, {0.0, 0.04, 0.0}), 0.01, 1e-12);
  Primitive cap;
  cap.shape = Shape::capsule;
  cap.size = {0.05, 0.1, 0};
  EXPECT_NEAR(signed_distance(cap, {0, 0, 0.25}), -0.1, 1e-12);
  EXPECT_NEAR(signed_distance(cap, {0.2, 0, 0.05}), -0.15, 1e-12);
}

TEST(Geometry, ClosestPointIsOnSurfaceAtTheSignedDistance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (const Primitive& g : shapes())
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p = g.world_t + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.4;
      const Eigen::Vector3d c = closest_surface_point(g, p);
      EXPECT_NEAR(signed_distance(g, c), 0.0, 1e-9);
      EXPECT_NEAR((c - p).norm(), std::abs(signed_distance(g, p)), 1e-9) << int(g.shape);
    }
}

TEST(Geometry, NoSurfaceSampleIsCloserThanTheDistance) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Primitive& g : shapes()) {
    const auto samples = surface_samples(g, 4000);
    for (const auto& s : samples) ASSERT_NEAR(signed_distance(g, s), 0.0, 1e-9);
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d p = g.world_t + Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.6;
      double nearest = 1e9;
      for (const auto& s : samples) nearest = std::min(nearest, (s - p).norm());
      const double d = std::abs(signed_distance(g, p));
      EXPECT_LE(d, nearest + 1e-9);
      EXPECT_GT(d, nearest - 0.04);  // samples are ~1-2 cm apart on these sizes
    }
  }
}

TEST(Geometry, UnionIsMaxAndPruningIsExact) {
  const auto gs = shapes();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double m = -1e9;
    for (const auto& g : gs) m = std::max(m, signed_distance(g, p));
    EXPECT_DOUBLE_EQ(union_signed_distance(gs, p), m);
  }
}

}  // namespace
}  // namespace rekep::scene
