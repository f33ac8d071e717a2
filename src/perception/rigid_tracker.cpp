#include "perception/rigid_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace rekep::perception {

namespace {

Eigen::Vector3f pixel_colour(const CameraFrame& f, int u, int v) {
  const cv::Vec3b c = f.rgb.at<cv::Vec3b>(v, u);
  return Eigen::Vector3f(c[0], c[1], c[2]) / 255.0f;
}

// Rotation angle (rad) of a rotation matrix.
double angle_of(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle(); }

// Rigid transform b ≈ T · a of paired points (Kabsch / Umeyama without scale).
Eigen::Isometry3d kabsch(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> A(3, long(a.size())), B(3, long(b.size()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    A.col(long(i)) = a[i];
    B.col(long(i)) = b[i];
  }
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.matrix() = Eigen::umeyama(A, B, false);
  return t;
}

// Calls fn(frame, u, v, p) for every `stride`-th pixel (both ways) of every frame that has a depth reading; p is
// its world point.
template <class F>
void for_each_depth_point(const std::vector<const CameraFrame*>& frames, int stride, F&& fn) {
  for (const CameraFrame* f : frames)
    for (int v = 0; v < f->intrinsics.height; v += stride)
      for (int u = 0; u < f->intrinsics.width; u += stride) {
        const float z = f->depth_at(u, v);
        if (z > 0.0f) fn(*f, u, v, f->back_project(u, v, z));
      }
}

}  // namespace

const char* to_string(TrackStatus s) {
  switch (s) {
    case TrackStatus::tracked: return "tracked";
    case TrackStatus::held: return "held";
    case TrackStatus::occluded: return "occluded";
    case TrackStatus::lost: return "lost";
    case TrackStatus::reacquired: return "reacquired";
  }
  return "?";
}

RigidTracker::RigidTracker(RigidTrackerConfig config, const Eigen::AlignedBox3d& region)
    : config_(config), region_(region) {
  if (config_.pixel_stride < 1 || !(config_.model_voxel > 0) || !(config_.grid_cell > 0) ||
      !(config_.fit_distance > 0) || config_.icp_iterations < 1 || config_.reacquire_yaws < 1)
    throw std::invalid_argument(
        "keypoint_tracker.rigid: pixel_stride, icp_iterations, reacquire_yaws must be >= 1 and model_voxel, "
        "grid_cell, fit_distance > 0");
  if (region_.isEmpty() || !region_.sizes().allFinite())
    throw std::invalid_argument("rigid tracker: the region box is empty or not finite");
  const Eigen::Vector3d n = (region_.sizes() / config_.grid_cell).array().ceil();
  dims_ = n.cast<int>().cwiseMax(1);
}

void RigidTracker::set_arms(const std::vector<ArmPrior>& arms) {
  ee_from_world_.clear();
  for (const ArmPrior& a : arms) ee_from_world_.push_back(a.ee.inverse().cast<float>());
}

bool RigidTracker::in_hand(const Eigen::Vector3f& p) const {
  for (const Eigen::Isometry3f& t : ee_from_world_) {
    const Eigen::Vector3f q = t * p;  // end-effector frame
    if (q.x() >= -config_.hand_length && q.x() <= config_.hand_front && std::abs(q.y()) <= config_.hand_half_width &&
        std::abs(q.z()) <= config_.hand_half_thickness)
      return true;
  }
  return false;
}

// Foreground points of the frames (above the support plane, in the region, outside the hands) into the grid.
void RigidTracker::scene_cloud(const std::vector<const CameraFrame*>& frames) {
  scene_.clear();
  scene_colour_.clear();
  const double floor = support_z_ + config_.support_margin;
  for_each_depth_point(frames, config_.pixel_stride, [&](const CameraFrame& f, int u, int v, const Eigen::Vector3d& p) {
    if (p.z() < floor || !region_.contains(p)) return;
    const Eigen::Vector3f pf = p.cast<float>();
    if (in_hand(pf)) return;
    scene_.push_back(pf);
    scene_colour_.push_back(pixel_colour(f, u, v));
  });
  // Held objects' points leave the cloud (they move with the hand; free objects must not fit to them).
  std::vector<char> drop(scene_.size(), 0);
  for (const Model& m : models_) {
    if (m.held_by < 0) continue;
    const Eigen::Isometry3f t = m.pose.cast<float>();
    const float r = m.radius + float(config_.fit_distance), r2 = r * r;
    const Eigen::Vector3f c = t * m.centroid;
    const float d2 = float(config_.model_voxel * config_.model_voxel * 4.0);
    for (std::size_t i = 0; i < scene_.size(); ++i) {
      if ((scene_[i] - c).squaredNorm() > r2) continue;
      for (const Eigen::Vector3f& q : m.points)
        if ((t * q - scene_[i]).squaredNorm() < d2) {
          drop[i] = 1;
          break;
        }
    }
  }
  // Counting sort into the grid cells.
  const long cells = long(dims_.x()) * dims_.y() * dims_.z();
  cell_start_.assign(std::size_t(cells) + 1, 0);
  scene_cell_.assign(scene_.size(), -1);
  const Eigen::Vector3d lo = region_.min();
  for (std::size_t i = 0; i < scene_.size(); ++i) {
    if (drop[i]) continue;
    const Eigen::Vector3i c = ((scene_[i].cast<double>() - lo) / config_.grid_cell).array().floor().cast<int>();
    const Eigen::Vector3i cc = c.cwiseMax(0).cwiseMin(dims_ - Eigen::Vector3i::Ones());
    scene_cell_[i] = (cc.z() * dims_.y() + cc.y()) * dims_.x() + cc.x();
    ++cell_start_[std::size_t(scene_cell_[i]) + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  const int kept = cell_start_.back();
  sorted_.resize(std::size_t(kept));
  sorted_colour_.resize(std::size_t(kept));
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < scene_.size(); ++i) {
    if (scene_cell_[i] < 0) continue;
    const int at = fill[std::size_t(scene_cell_[i])]++;
    sorted_[std::size_t(at)] = scene_[i];
    sorted_colour_[std::size_t(at)] = scene_colour_[i];
  }
}

// Index (into sorted_) of the scene point nearest p in position + colour_weight · colour, within `gate`; -1 if none.
int RigidTracker::nearest(const Eigen::Vector3f& p, const Eigen::Vector3f& colour, float gate, float& distance) const {
  const Eigen::Vector3d lo = region_.min();
  const Eigen::Vector3i c = ((p.cast<double>() - lo) / config_.grid_cell).array().floor().cast<int>();
  const int reach = int(std::ceil(gate / config_.grid_cell));
  const float w = float(config_.colour_weight);
  float best = gate * gate;
  int at = -1;
  for (int z = std::max(0, c.z() - reach); z <= std::min(dims_.z() - 1, c.z() + reach); ++z)
    for (int y = std::max(0, c.y() - reach); y <= std::min(dims_.y() - 1, c.y() + reach); ++y)
      for (int x = std::max(0, c.x() - reach); x <= std::min(dims_.x() - 1, c.x() + reach); ++x) {
        const int cell = (z * dims_.y() + y) * dims_.x() + x;
        for (int i = cell_start_[std::size_t(cell)]; i < cell_start_[std::size_t(cell) + 1]; ++i) {
          const float d2 = (sorted_[std::size_t(i)] - p).squaredNorm() +
                           w * w * (sorted_colour_[std::size_t(i)] - colour).squaredNorm();
          if (d2 < best) {
            best = d2;
            at = i;
          }
        }
      }
  distance = std::sqrt(best);
  return at;
}

// Fitness of `pose`: which model points some camera sees (in view, not behind the measured depth, not in a
// hand), and the fraction of those with a scene point within fit_distance.
RigidTracker::Fit RigidTracker::evaluate(const Model& m, const Eigen::Isometry3d& pose,
                                         const std::vector<const CameraFrame*>& frames) {
  Fit f;
  f.pose = pose;
  visible_.assign(m.points.size(), 0);
  int inliers = 0;
  double inlier_distance = 0;
  const Eigen::Isometry3f t = pose.cast<float>();
  camera_from_world_.clear();
  for (const CameraFrame* fr : frames) camera_from_world_.push_back(fr->world_from_camera.inverse().cast<float>());
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const Eigen::Vector3f p = t * m.points[i];
    if (in_hand(p)) continue;
    bool seen = false;
    for (std::size_t ci = 0; ci < frames.size(); ++ci) {
      const CameraFrame* fr = frames[ci];
      const Eigen::Vector3f c = camera_from_world_[ci] * p;
      if (c.z() <= 0) continue;
      const Intrinsics& k = fr->intrinsics;
      const int u = int(std::lround(k.fx * c.x() / c.z() + k.cx)), v = int(std::lround(k.fy * c.y() / c.z() + k.cy));
      if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
      const float d = fr->depth_at(u, v);
      if (d <= 0.0f || d < c.z() - config_.occlusion_band) continue;  // no return, or something in front
      seen = true;
      break;
    }
    if (!seen) continue;
    visible_[i] = 1;
    ++f.visible;
    float dist = 0;
    if (nearest(p, m.colours[i], float(config_.fit_distance), dist) >= 0) ++inliers, inlier_distance += dist;
  }
  f.fitness = f.visible > 0 ? double(inliers) / f.visible : 0.0;
  f.residual = inliers > 0 ? inlier_distance / inliers : 0.0;
  return f;
}

// Point-to-point ICP of the model's visible points against the scene cloud, from `pose`.
RigidTracker::Fit RigidTracker::icp(const Model& m, Eigen::Isometry3d pose,
                                    const std::vector<const CameraFrame*>& frames) {
  std::vector<Eigen::Vector3d> a, b;
  const int n = config_.icp_iterations;
  for (int it = 0; it < n; ++it) {
    if (it % 4 == 0) evaluate(m, pose, frames);  // refreshes visible_ (which model points a camera sees)
    // The gate shrinks geometrically from icp_gate to 1.5 · fit_distance: early iterations reach, late ones reject.
    const double g0 = std::max(config_.icp_gate, 1.5 * config_.fit_distance), g1 = 1.5 * config_.fit_distance;
    const float gate = float(n > 1 ? g0 * std::pow(g1 / g0, double(it) / (n - 1)) : g1);
    a.clear();
    b.clear();
    const Eigen::Isometry3f t = pose.cast<float>();
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      if (!visible_[i]) continue;
      const Eigen::Vector3f p = t * m.points[i];
      float dist = 0;
      const int j = nearest(p, m.colours[i], gate, dist);
      if (j < 0) continue;
      a.push_back(p.cast<double>());
      b.push_back(sorted_[std::size_t(j)].cast<double>());
    }
    if (a.size() < 6) break;
    const Eigen::Isometry3d step = kabsch(a, b);
    pose = step * pose;
    if (step.translation().norm() < 2e-4 && angle_of(step.linear()) < 2e-3) break;
  }
  return evaluate(m, pose, frames);
}

// Global search for a lost object: connected foreground clusters of about its size, yaw hypotheses about world
// z through the cluster's centroid, each refined by ICP. `best` gets the highest fitness (ties broken towards
// the smallest rotation from the last pose). Returns whether it reaches min_fitness with enough visible points.
bool RigidTracker::reacquire(const Model& m, const std::vector<const CameraFrame*>& frames, Fit& best) {
  const int cells = int(cell_start_.size()) - 1;
  std::vector<int> label(std::size_t(cells), -1);
  std::vector<int> stack;
  const Eigen::Isometry3d last = m.pose;
  double best_score = -1;
  bool any = false;
  for (int seed = 0; seed < cells; ++seed) {
    if (label[std::size_t(seed)] >= 0 || cell_start_[std::size_t(seed)] == cell_start_[std::size_t(seed) + 1]) continue;
    // Flood fill over occupied cells (26-neighbourhood).
    std::vector<int> members;
    stack.assign(1, seed);
    label[std::size_t(seed)] = seed;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      members.push_back(c);
      const int x = c % dims_.x(), y = (c / dims_.x()) % dims_.y(), z = c / (dims_.x() * dims_.y());
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int X = x + dx, Y = y + dy, Z = z + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= dims_.x() || Y >= dims_.y() || Z >= dims_.z()) continue;
            const int nc = (Z * dims_.y() + Y) * dims_.x() + X;
            if (label[std::size_t(nc)] >= 0 || cell_start_[std::size_t(nc)] == cell_start_[std::size_t(nc) + 1])
              continue;
            label[std::size_t(nc)] = seed;
            stack.push_back(nc);
          }
    }
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    int count = 0;
    for (int c : members)
      for (int i = cell_start_[std::size_t(c)]; i < cell_start_[std::size_t(c) + 1]; ++i) {
        centroid += sorted_[std::size_t(i)].cast<double>();
        ++count;
      }
    centroid /= std::max(count, 1);
    double radius = 0;
    for (int c : members)
      for (int i = cell_start_[std::size_t(c)]; i < cell_start_[std::size_t(c) + 1]; ++i)
        radius = std::max(radius, (sorted_[std::size_t(i)].cast<double>() - centroid).norm());
    // A cluster of about the model's size (a partial view is smaller, a merge with another thing larger).
    if (radius < 0.4 * m.radius || radius > 1.6 * m.radius + 0.01) continue;
    const Eigen::Vector3d mc = m.centroid.cast<double>();
    for (int base = 0; base < 2; ++base) {
      const Eigen::Matrix3d r0 = base == 0 ? Eigen::Matrix3d(last.linear()) : Eigen::Matrix3d::Identity().eval();
      for (int k = 0; k < config_.reacquire_yaws; ++k) {
        const double yaw = 2.0 * M_PI * k / config_.reacquire_yaws;
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r0;
        t.translation() = centroid - t.linear() * mc;
        const Fit f = icp(m, t, frames);
        if (f.visible < std::max(6.0, config_.min_visible * double(m.points.size()))) continue;
        const double score = f.fitness - 0.02 * angle_of(f.pose.linear() * last.linear().transpose());
        if (score > best_score) {
          best_score = score;
          best = f;
          any = true;
        }
      }
    }
  }
  return any && best.fitness >= config_.min_fitness;
}

int RigidTracker::initialize(const math::Points3& keypoints, const std::vector<int>& groups,
                             const std::vector<const CameraFrame*>& frames, const std::vector<ArmPrior>& arms) {
  if (!keypoints.allFinite()) throw std::invalid_argument("rigid tracker: keypoints must be finite");
  if (std::size_t(keypoints.rows()) != groups.size())
    throw std::invalid_argument("rigid tracker: " + std::to_string(keypoints.rows()) + " keypoints but " +
                                std::to_string(groups.size()) + " group ids");
  if (frames.empty()) throw std::invalid_argument("rigid tracker: no camera frames given");
  for (const CameraFrame* f : frames) {
    if (!f) throw std::invalid_argument("rigid tracker: a frame is null");
    f->validate();
  }
  // Support plane: the most common world z (1 mm bins) of the depth points in the region.
  std::map<long, int> histogram;
  const Eigen::Vector3d lo = region_.min(), hi = region_.max();
  for_each_depth_point(frames, config_.pixel_stride, [&](const CameraFrame&, int, int, const Eigen::Vector3d& p) {
    if (p.x() < lo.x() || p.y() < lo.y() || p.x() > hi.x() || p.y() > hi.y()) return;
    ++histogram[long(std::floor(p.z() / 0.001))];
  });
  if (histogram.empty())
    throw std::invalid_argument("rigid tracker: no depth point of any camera lies in the region (no support plane)");
  set_arms(arms);
  const auto mode = std::max_element(histogram.begin(), histogram.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  support_z_ = (double(mode->first) + 1.0) * 0.001;  // top of the bin

  // Foreground voxels (model_voxel) with mean colour.
  models_.clear();
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), colour = Eigen::Vector3d::Zero();
    int n = 0;
    int owner = -1;
  };
  std::unordered_map<long long, Voxel> voxels;
  const double vs = config_.model_voxel;
  auto key = [](const Eigen::Vector3i& c) {
    return ((long long)(c.x() + 1048576) << 42) | ((long long)(c.y() + 1048576) << 21) | (long long)(c.z() + 1048576);
  };
  for_each_depth_point(frames, config_.pixel_stride, [&](const CameraFrame& f, int u, int v, const Eigen::Vector3d& p) {
    if (p.z() < support_z_ + config_.support_margin || !region_.contains(p) || in_hand(p.cast<float>())) return;
    Voxel& vx = voxels[key((p / vs).array().floor().cast<int>())];
    vx.sum += p;
    vx.colour += pixel_colour(f, u, v).cast<double>();
    ++vx.n;
  });
  std::vector<int> ids;
  for (int g : groups)
    if (g >= 0 && std::find(ids.begin(), ids.end(), g) == ids.end()) ids.push_back(g);
  std::sort(ids.begin(), ids.end());
  // Region growing per group (5×5×5-voxel neighbourhood bridges sampling gaps), within model_radius of a keypoint.
  for (int g : ids) {
    std::vector<Eigen::Vector3d> kps;
    for (Eigen::Index i = 0; i < keypoints.rows(); ++i)
      if (groups[std::size_t(i)] == g) kps.push_back(keypoints.row(i).transpose());
    auto near_keypoint = [&](const Eigen::Vector3d& p, double r) {
      for (const Eigen::Vector3d& k : kps)
        if ((p - k).norm() <= r) return true;
      return false;
    };
    std::vector<long long> stack;
    for (auto& [k, vx] : voxels)
      if (vx.owner < 0 && near_keypoint(vx.sum / vx.n, config_.seed_radius)) {
        vx.owner = g;
        stack.push_back(k);
      }
    Model m;
    m.group = g;
    while (!stack.empty()) {
      const long long k = stack.back();
      stack.pop_back();
      const Voxel& vx = voxels.at(k);
      const Eigen::Vector3d p = vx.sum / vx.n;
      m.points.push_back(p.cast<float>());
      m.colours.push_back((vx.colour / vx.n).cast<float>());
      const Eigen::Vector3i c = (p / vs).array().floor().cast<int>();
      for (int dz = -2; dz <= 2; ++dz)
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx) {
            const auto it = voxels.find(key(c + Eigen::Vector3i(dx, dy, dz)));
            if (it == voxels.end() || it->second.owner >= 0) continue;
            if (!near_keypoint(it->second.sum / it->second.n, config_.model_radius)) continue;
            it->second.owner = g;
            stack.push_back(it->first);
          }
    }
    if (m.points.size() < 6) continue;
    for (const Eigen::Vector3f& p : m.points) m.centroid += p / float(m.points.size());
    for (const Eigen::Vector3f& p : m.points) m.radius = std::max(m.radius, (p - m.centroid).norm());
    models_.push_back(std::move(m));
  }
  initial_ = keypoints;
  last_ee_.clear();
  for (const ArmPrior& a : arms) last_ee_.push_back(a.ee);
  keypoint_model_.assign(groups.size(), -1);
  for (std::size_t i = 0; i < groups.size(); ++i)
    for (std::size_t j = 0; j < models_.size(); ++j)
      if (models_[j].group == groups[i]) keypoint_model_[i] = int(j);
  result_.positions = keypoints;
  result_.found.assign(groups.size(), false);
  result_.confidence.assign(groups.size(), 0.0);
  for (std::size_t i = 0; i < groups.size(); ++i) result_.found[i] = keypoint_model_[i] >= 0;
  result_.groups.clear();
  for (const Model& m : models_) {
    GroupTrack g;
    g.group = m.group;
    g.model_points = int(m.points.size());
    g.fitness = 1.0;
    result_.groups.push_back(g);
  }
  return int(models_.size());
}

const RigidTrackResult& RigidTracker::update(const std::vector<const CameraFrame*>& frames,
                                             const std::vector<ArmPrior>& arms) {
  if (frames.empty()) throw std::invalid_argument("rigid tracker: no camera frames given");
  for (const CameraFrame* f : frames) {
    if (!f) throw std::invalid_argument("rigid tracker: a frame is null");
    f->validate();
  }
  set_arms(arms);
  // Held objects first: the end-effector's motion since the grasp is their pose.
  for (Model& m : models_) {
    int by = -1;
    for (std::size_t a = 0; a < arms.size(); ++a)
      if (arms[a].held_group == m.group) by = int(a);
    // Grasped since the last update: the pose then (the last estimate) against the hand then.
    if (by >= 0 && m.held_by != by) {
      const Eigen::Isometry3d then =
          std::size_t(by) < last_ee_.size() ? last_ee_[std::size_t(by)] : arms[std::size_t(by)].ee;
      m.ee_from_object = then.inverse() * m.pose;
    }
    m.held_by = by;
    if (by >= 0) m.pose = arms[std::size_t(by)].ee * m.ee_from_object;
  }
  scene_cloud(frames);
  for (std::size_t j = 0; j < models_.size(); ++j) {
    Model& m = models_[j];
    GroupTrack& g = result_.groups[j];
    const double need = std::max(6.0, config_.min_visible * double(m.points.size()));
    if (m.held_by >= 0) {
      const Fit f = evaluate(m, m.pose, frames);  // a check only: the hand hides most of it
      g.status = TrackStatus::held;
      g.fitness = f.fitness;
      g.visible = f.visible;
    } else {
      Fit f = icp(m, m.pose, frames);
      if (f.fitness >= config_.min_fitness && f.visible >= need) {
        // Away from the hands, the last pose stays unless the new fit explains the depth better: an object
        // symmetric about an axis (the holder) fits as well turned about it, and what each frame shows of it (the
        // arm passing, the model's few stray points) would otherwise slide its fit round, update after update,
        // with its keypoints. Near a hand it may be moving a little at a time (pushed by the closing fingers).
        const Eigen::Vector3d centre = m.pose * m.centroid.cast<double>();
        bool may_stay = config_.stay_distance > 0;  // 0: always move
        for (const ArmPrior& a : arms)
          may_stay = may_stay && (a.ee.translation() - centre).norm() >= m.radius + config_.stay_hand_distance;
        const Fit still = may_stay ? evaluate(m, m.pose, frames) : Fit{};
        if (may_stay && still.fitness >= f.fitness - 0.01 && still.residual <= f.residual + config_.stay_distance)
          f = still;
        else
          m.pose = f.pose;
        g.status = TrackStatus::tracked;
      } else {
        Fit best;
        // Too little of it in view from where it was: occluded unless a search finds it elsewhere.
        const bool hidden = evaluate(m, m.pose, frames).visible < need;
        if (reacquire(m, frames, best)) {
          m.pose = best.pose;
          f = best;
          g.status = TrackStatus::reacquired;
        } else {
          g.status = hidden ? TrackStatus::occluded : TrackStatus::lost;  // hold the last good pose
        }
      }
      g.fitness = f.fitness;
      g.visible = f.visible;
    }
    g.pose = m.pose;
  }
  last_ee_.clear();
  for (const ArmPrior& a : arms) last_ee_.push_back(a.ee);
  for (Eigen::Index i = 0; i < initial_.rows(); ++i) {
    const int j = keypoint_model_[std::size_t(i)];
    if (j < 0) continue;
    const Model& m = models_[std::size_t(j)];
    const GroupTrack& g = result_.groups[std::size_t(j)];
    result_.positions.row(i) = (m.pose * Eigen::Vector3d(initial_.row(i).transpose())).transpose();
    result_.found[std::size_t(i)] =
        g.status == TrackStatus::tracked || g.status == TrackStatus::held || g.status == TrackStatus::reacquired;
    result_.confidence[std::size_t(i)] = g.fitness;
  }
  return result_;
}

}  // namespace rekep::perception
