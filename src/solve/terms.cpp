#include "solve/terms.hpp"

#include <cmath>

namespace rekep::solve {

PoseTerms::PoseTerms(const math::Pose& ee, const math::Points3& keypoints, const std::vector<bool>& movable,
                     const math::Points3& collision, const scene::Esdf* esdf)
    : esdf_(esdf), kp_(keypoints) {
  const math::Pose c = ee.inverse();
  collision_local_.resize(collision.rows(), 3);
  for (Eigen::Index i = 0; i < collision.rows(); ++i)
    collision_local_.row(i) = (c * math::Vec3(collision.row(i).transpose())).transpose();
  for (Eigen::Index i = 0; i < keypoints.rows(); ++i)
    if (i < Eigen::Index(movable.size()) && movable[i]) movable_.push_back(int(i));
  movable_local_.resize(Eigen::Index(movable_.size()), 3);
  for (std::size_t m = 0; m < movable_.size(); ++m)
    movable_local_.row(Eigen::Index(m)) = (c * math::Vec3(keypoints.row(movable_[m]).transpose())).transpose();
  d_kp_.assign(3 * std::size_t(keypoints.rows()) + 3, 0.0);
}

double PoseTerms::collision(const math::Mat3& R, const math::Vec3& t, double margin, math::Vec3* g_t,
                            math::Vec3* g_body) const {
  if (!esdf_ || esdf_->empty()) return 0.0;
  double cost = 0.0;
  math::Vec3 gt = math::Vec3::Zero(), gb = math::Vec3::Zero();
  const bool grad = g_t != nullptr;
  math::Vec3 g;
  for (Eigen::Index i = 0; i < collision_local_.rows(); ++i) {
    const math::Vec3 q = collision_local_.row(i).transpose();
    const math::Vec3 w = R * q + t;
    const double d = esdf_->value(w, grad ? &g : nullptr) + margin;
    if (d > 0.0) {
      cost += d;
      if (grad) {
        gt += g;
        gb += q.cross(R.transpose() * g);
      }
    }
  }
  if (grad) {
    *g_t += gt;
    *g_body += gb;
  }
  return cost;
}

double PoseTerms::constraints(const ConstraintList& cs, const math::Mat3& R, const math::Vec3& t, double penalty,
                              double* values, int* nonfinite, math::Vec3* g_t, math::Vec3* g_body) {
  if (cs.empty()) return 0.0;
  for (std::size_t m = 0; m < movable_.size(); ++m)
    kp_.row(movable_[m]) = (R * movable_local_.row(Eigen::Index(m)).transpose() + t).transpose();
  const int K = int(kp_.rows());
  const bool grad = g_t != nullptr;
  double cost = 0.0;
  double d_ee[3];
  for (std::size_t i = 0; i < cs.size(); ++i) {
    const double c = cs[i]->evaluate(t.data(), kp_.data(), K, grad ? d_ee : nullptr, grad ? d_kp_.data() : nullptr);
    if (values) values[i] = c;
    if (!std::isfinite(c)) {
      cost += penalty;
      if (nonfinite) ++*nonfinite;
      continue;
    }
    if (c <= 0.0) continue;
    cost += c;
    if (!grad) continue;
    math::Vec3 gt(d_ee[0], d_ee[1], d_ee[2]), gb = math::Vec3::Zero();
    for (std::size_t m = 0; m < movable_.size(); ++m) {
      const math::Vec3 dk(d_kp_[3 * movable_[m]], d_kp_[3 * movable_[m] + 1], d_kp_[3 * movable_[m] + 2]);
      gt += dk;
      gb += math::Vec3(movable_local_.row(Eigen::Index(m)).transpose()).cross(R.transpose() * dk);
    }
    if (gt.allFinite() && gb.allFinite()) {  // a finite value with a non-finite slope: no direction to follow
      *g_t += gt;
      *g_body += gb;
    }
  }
  return cost;
}

}  // namespace rekep::solve
