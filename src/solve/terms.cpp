#include "solve/terms.hpp"

#include <cmath>
#include <cstring>

namespace rekep::solve {

PoseTerms::PoseTerms(const math::Pose& ee, const math::Points3& keypoints, const std::vector<bool>& movable,
                     const math::Points3& collision, const scene::Esdf* esdf, const math::Pose* other_ee,
                     const std::vector<bool>* other_movable)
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
  if (other_ee && other_movable) {
    const math::Pose co = other_ee->inverse();
    for (Eigen::Index i = 0; i < keypoints.rows(); ++i)
      if (i < Eigen::Index(other_movable->size()) && (*other_movable)[std::size_t(i)] &&
          !(i < Eigen::Index(movable.size()) && movable[std::size_t(i)]))
        carried_.push_back(int(i));
    carried_local_.resize(Eigen::Index(carried_.size()), 3);
    carried_observed_.resize(Eigen::Index(carried_.size()), 3);
    for (std::size_t m = 0; m < carried_.size(); ++m) {
      carried_observed_.row(Eigen::Index(m)) = keypoints.row(carried_[m]);
      carried_local_.row(Eigen::Index(m)) = (co * math::Vec3(keypoints.row(carried_[m]).transpose())).transpose();
    }
  }
  d_kp_.assign(3 * std::size_t(keypoints.rows()) + 3, 0.0);
}

double PoseTerms::collision(const math::Mat3& R, const math::Vec3& t, double margin, math::Vec3* g_t,
                            math::Vec3* g_body) const {
  if (!esdf_ || esdf_->empty()) return 0.0;
  math::Vec3 gt, gb;
  const double cost = esdf_->sum_above(R, t, collision_local_.data(), collision_local_.rows(), -margin,
                                       g_t ? &gt : nullptr, g_t ? &gb : nullptr);
  if (g_t) {
    *g_t += gt;
    *g_body += gb;
  }
  return cost;
}

double PoseTerms::constraints(const ConstraintList& cs, const math::Mat3& R, const math::Vec3& t, double penalty,
                              double* values, int* nonfinite, math::Vec3* g_t, math::Vec3* g_body, Carrier* other) {
  if (cs.empty()) return 0.0;
  for (std::size_t m = 0; m < movable_.size(); ++m)
    kp_.row(movable_[m]) = (R * movable_local_.row(Eigen::Index(m)).transpose() + t).transpose();
  for (std::size_t m = 0; m < carried_.size(); ++m) {  // the other arm's candidate, else as observed
    if (other)
      kp_.row(carried_[m]) = (other->R * carried_local_.row(Eigen::Index(m)).transpose() + other->t).transpose();
    else
      kp_.row(carried_[m]) = carried_observed_.row(Eigen::Index(m));
  }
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
    math::Vec3 ot = math::Vec3::Zero(), ob = math::Vec3::Zero();
    if (other)
      for (std::size_t m = 0; m < carried_.size(); ++m) {
        const math::Vec3 dk(d_kp_[3 * carried_[m]], d_kp_[3 * carried_[m] + 1], d_kp_[3 * carried_[m] + 2]);
        ot += dk;
        ob += math::Vec3(carried_local_.row(Eigen::Index(m)).transpose()).cross(other->R.transpose() * dk);
      }
    // A finite value with a non-finite slope: no direction to follow.
    if (gt.allFinite() && gb.allFinite() && ot.allFinite() && ob.allFinite()) {
      *g_t += gt;
      *g_body += gb;
      if (other) {
        other->g_t += ot;
        other->g_body += ob;
      }
    }
  }
  return cost;
}

IkMemo::IkMemo(int capacity) {
  if (capacity <= 0) return;
  std::size_t n = 1;
  while (n < 2 * std::size_t(capacity)) n <<= 1;  // at most half full: short probe runs
  slots_.resize(n);
  mask_ = n - 1;
  limit_ = std::size_t(capacity);
}

void IkMemo::clear() {
  size_ = 0;
  if (++generation_ == 0) {  // wrapped: every slot's generation becomes stale explicitly
    for (Slot& s : slots_) s.generation = 0;
    generation_ = 1;
  }
}

std::size_t IkMemo::slot_of(const Key& k) const {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (std::uint64_t v : k) h = (h ^ v) * 0x100000001b3ull + (h >> 29);
  std::size_t i = std::size_t(h) & mask_;
  while (slots_[i].generation == generation_ && slots_[i].key != k) i = (i + 1) & mask_;
  return i;
}

IkMemo::Key IkMemo::key_of(const double* x) {
  Key k;
  std::memcpy(k.data(), x, sizeof k);
  return k;
}

const IkMemo::Answer* IkMemo::find(const double* x) const {
  if (slots_.empty()) return nullptr;
  const Slot& s = slots_[slot_of(key_of(x))];
  return s.generation == generation_ ? &s.answer : nullptr;
}

void IkMemo::insert(const double* x, const Answer& a) {
  if (size_ >= limit_) return;
  const Key k = key_of(x);
  Slot& s = slots_[slot_of(k)];
  if (s.generation != generation_) ++size_;
  s = {k, a, generation_};
}

IkMemo::Answer reachability(const robot::InverseKinematics& ik, const math::Vec3& t, const math::Mat3& R,
                            const Eigen::VectorXd& seed, const double* x, IkMemo* memo, bool* solved) {
  if (const IkMemo::Answer* known = memo ? memo->find(x) : nullptr) {
    *solved = false;
    return *known;
  }
  *solved = true;
  math::Pose target;
  target.position = t;
  target.orientation = math::Quat(R);
  const robot::IkResult r = ik.solve_if_reachable(target, seed);  // out of reach: same cost, no solve
  IkMemo::Answer a;
  a.success = r.success;
  a.restarts = r.restarts;
  const Eigen::VectorXd& q0 = ik.reset_posture();
  const auto n = q0.size() - 1;  // the last joint (wrist roll) is excluded, as the reference
  a.reset_distance =
      r.success && r.q.size() == q0.size() && n > 0 ? (r.q.head(n) - q0.head(n)).norm() : INFINITY;  // → reset_clip
  if (memo) memo->insert(x, a);
  return a;
}

}  // namespace rekep::solve
