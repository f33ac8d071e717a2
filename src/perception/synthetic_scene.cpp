#include "perception/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rekep::perception {

namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();

// Nearest positive ray parameter t of o + t·d (local frame) on the primitive's surface, with the local normal.
double intersect(const Primitive& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d& n) {
  double best = kNoHit;
  auto consider = [&](double t, const Eigen::Vector3d& normal) {
    if (t > 1e-9 && t < best) {
      best = t;
      n = normal;
    }
  };
  switch (s.shape) {
    case Primitive::Shape::box: {
      double t0 = -kNoHit, t1 = kNoHit;
      int axis = -1;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-15) {
          if (std::abs(o[a]) > s.size[a]) return kNoHit;
          continue;
        }
        double ta = (-s.size[a] - o[a]) / d[a], tb = (s.size[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) {
          t0 = ta;
          axis = a;
        }
        t1 = std::min(t1, tb);
      }
      if (t0 > t1 || axis < 0) return kNoHit;
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      normal[axis] = d[axis] > 0 ? -1.0 : 1.0;
      consider(t0, normal);
      break;
    }
    case Primitive::Shape::sphere: {
      const double r = s.size.x(), a = d.dot(d), b = o.dot(d), c = o.dot(o) - r * r, disc = b * b - a * c;
      if (disc < 0) return kNoHit;
      const double t = (-b - std::sqrt(disc)) / a;
      consider(t, (o + t * d) / r);
      break;
    }
    case Primitive::Shape::cylinder: {
      const double r = s.size.x(), h = s.size.z();
      const double a = d.x() * d.x() + d.y() * d.y(), b = o.x() * d.x() + o.y() * d.y(),
                   c = o.x() * o.x() + o.y() * o.y() - r * r;
      if (a > 1e-15 && b * b - a * c >= 0) {
        const double t = (-b - std::sqrt(b * b - a * c)) / a;
        const Eigen::Vector3d p = o + t * d;
        if (std::abs(p.z()) <= h) consider(t, Eigen::Vector3d(p.x() / r, p.y() / r, 0));
      }
      if (std::abs(d.z()) > 1e-15)
        for (double zc : {-h, h}) {
          const double t = (zc - o.z()) / d.z();
          const Eigen::Vector3d p = o + t * d;
          if (p.x() * p.x() + p.y() * p.y() <= r * r) consider(t, Eigen::Vector3d(0, 0, zc > 0 ? 1 : -1));
        }
      break;
    }
  }
  return best;
}

}  // namespace

scene::Primitive Primitive::geometry() const {
  scene::Primitive g;
  switch (shape) {
    case Shape::box: g.shape = scene::Shape::box, g.size = size; break;
    case Shape::sphere: g.shape = scene::Shape::sphere, g.size = size; break;
    case Shape::cylinder: g.shape = scene::Shape::cylinder, g.size = Eigen::Vector3d(size.x(), size.z(), 0); break;
  }
  g.world_R = world_from_local.rotation();
  g.world_t = world_from_local.translation();
  return g;
}

double Primitive::signed_distance(const Eigen::Vector3d& pw) const { return scene::signed_distance(geometry(), pw); }

double SyntheticScene::signed_distance(const Eigen::Vector3d& p, const std::vector<int>& excluded) const {
  double d = -1e3;
  for (const Primitive& s : primitives)
    if (std::find(excluded.begin(), excluded.end(), s.object) == excluded.end()) d = std::max(d, s.signed_distance(p));
  return d;
}

RenderedView SyntheticScene::render(const std::string& camera, const Intrinsics& k,
                                    const Eigen::Isometry3d& world_from_camera, double time) const {
  RenderedView view;
  CameraFrame& f = view.frame;
  f.camera = camera;
  f.intrinsics = k;
  f.world_from_camera = world_from_camera;
  f.time = time;
  f.rgb = cv::Mat(k.height, k.width, CV_8UC3, cv::Scalar(40, 40, 40));
  f.depth = cv::Mat(k.height, k.width, CV_32FC1, cv::Scalar(0));
  f.segmentation = cv::Mat(k.height, k.width, CV_32SC1, cv::Scalar(-1));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  view.local_points = cv::Mat(k.height, k.width, CV_32FC3, cv::Scalar(nan, nan, nan));
  view.primitive = cv::Mat(k.height, k.width, CV_32SC1, cv::Scalar(-1));
  // Each primitive's camera-to-local transform once.
  std::vector<Eigen::Isometry3d> local_from_camera;
  for (const Primitive& s : primitives) local_from_camera.push_back(s.world_from_local.inverse() * world_from_camera);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray = k.pixel_ray(u, v);  // z = 1: the ray parameter is the z-depth
      double best = kNoHit;
      int hit = -1;
      Eigen::Vector3d normal_local = Eigen::Vector3d::UnitZ(), hit_local = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < primitives.size(); ++i) {
        const Eigen::Vector3d o = local_from_camera[i].translation(), d = local_from_camera[i].linear() * ray;
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        const double t = intersect(primitives[i], o, d, n);
        if (t < best) {
          best = t;
          hit = int(i);
          normal_local = n;
          hit_local = o + t * d;
        }
      }
      if (hit < 0) continue;
      const Primitive& s = primitives[hit];
      f.depth.at<float>(v, u) = float(best);
      f.segmentation.at<int>(v, u) = s.object;
      view.primitive.at<int>(v, u) = hit;
      view.local_points.at<cv::Vec3f>(v, u) =
          cv::Vec3f(float(hit_local.x()), float(hit_local.y()), float(hit_local.z()));
      cv::Vec3b c = s.colour;
      if (s.stripe_period > 0 && std::fmod(std::floor(hit_local.z() / (0.5 * s.stripe_period)), 2.0) != 0.0)
        c = s.stripe_colour;
      const Eigen::Vector3d n_cam = local_from_camera[hit].linear().transpose() * normal_local;
      const double shade = 0.45 + 0.55 * std::abs(n_cam.dot(ray.normalized()));
      for (int ch = 0; ch < 3; ++ch) f.rgb.at<cv::Vec3b>(v, u)[ch] = cv::saturate_cast<uchar>(shade * c[ch]);
    }
  return view;
}

}  // namespace rekep::perception
