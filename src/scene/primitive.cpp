#include "scene/primitive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rekep::scene {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Standard signed distance (positive OUTSIDE) in the geom frame; the public functions flip the sign.
double outside_distance_local(Shape s, const Vector3d& size, const Vector3d& p) {
  switch (s) {
    case Shape::sphere: return p.norm() - size.x();
    case Shape::capsule: {
      const Vector3d q(p.x(), p.y(), p.z() - std::clamp(p.z(), -size.y(), size.y()));
      return q.norm() - size.x();
    }
    case Shape::cylinder: {
      const Vector2d d(std::hypot(p.x(), p.y()) - size.x(), std::abs(p.z()) - size.y());
      return std::min(std::max(d.x(), d.y()), 0.0) + d.cwiseMax(0.0).norm();
    }
    case Shape::box: {
      const Vector3d q = p.cwiseAbs() - size;
      return std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm();
    }
  }
  return 0.0;
}

// Unit vector along xy of p, or +x when p lies on the axis.
Vector2d radial(const Vector3d& p) {
  const double r = std::hypot(p.x(), p.y());
  return r > 1e-12 ? Vector2d(p.x() / r, p.y() / r) : Vector2d(1, 0);
}

Vector3d closest_local(Shape s, const Vector3d& size, const Vector3d& p) {
  switch (s) {
    case Shape::sphere: {
      const double n = p.norm();
      return n > 1e-12 ? Vector3d(p * (size.x() / n)) : Vector3d(0, 0, size.x());
    }
    case Shape::capsule: {
      const Vector3d c(0, 0, std::clamp(p.z(), -size.y(), size.y()));
      const Vector3d d = p - c;
      const double n = d.norm();
      return n > 1e-12 ? Vector3d(c + d * (size.x() / n)) : Vector3d(c + Vector3d(size.x(), 0, 0));
    }
    case Shape::cylinder: {
      // Nearest of: the side (radial projection, height clamped) and the cap on p's side (xy clamped to the disk).
      const Vector2d u = radial(p);
      const Vector3d side(u.x() * size.x(), u.y() * size.x(), std::clamp(p.z(), -size.y(), size.y()));
      const double r = std::hypot(p.x(), p.y());
      const double k = r > size.x() ? size.x() / r : 1.0;
      const Vector3d cap(p.x() * k, p.y() * k, p.z() >= 0 ? size.y() : -size.y());
      return (side - p).squaredNorm() <= (cap - p).squaredNorm() ? side : cap;
    }
    case Shape::box: {
      const Vector3d q = p.cwiseAbs() - size;
      if (q.maxCoeff() > 0) return p.cwiseMax(-size).cwiseMin(size);  // outside: clamp onto the box
      Eigen::Index axis = 0;
      q.maxCoeff(&axis);  // inside: push onto the nearest face
      Vector3d c = p;
      c[axis] = p[axis] >= 0 ? size[axis] : -size[axis];
      return c;
    }
  }
  return p;
}

}  // namespace

double Primitive::bounding_radius() const {
  switch (shape) {
    case Shape::sphere: return size.x();
    case Shape::capsule: return size.x() + size.y();
    case Shape::cylinder: return std::hypot(size.x(), size.y());
    case Shape::box: return size.norm();
  }
  return 0.0;
}

double signed_distance(const Primitive& g, const Vector3d& p) {
  return -outside_distance_local(g.shape, g.size, g.world_R.transpose() * (p - g.world_t));
}

Vector3d closest_surface_point(const Primitive& g, const Vector3d& p) {
  return g.world_R * closest_local(g.shape, g.size, g.world_R.transpose() * (p - g.world_t)) + g.world_t;
}

double union_signed_distance(const std::vector<Primitive>& gs, const Vector3d& p) {
  double best = -std::numeric_limits<double>::infinity();
  for (const Primitive& g : gs) {
    // Inside-positive distance is at most bounding_radius − |p − centre|: skip when that cannot win.
    if (g.bounding_radius() - (p - g.world_t).norm() <= best) continue;
    best = std::max(best, signed_distance(g, p));
  }
  return best;
}

std::vector<Vector3d> surface_samples(const Primitive& g, int count) {
  std::vector<Vector3d> out;
  out.reserve(std::max(count, 0));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double R = 2.0 * g.bounding_radius();
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / count;
    const double r = std::sqrt(1.0 - z * z);
    const Vector3d dir(r * std::cos(golden * i), r * std::sin(golden * i), z);
    out.push_back(closest_surface_point(g, g.world_t + g.world_R * (R * dir)));
  }
  return out;
}

}  // namespace rekep::scene
