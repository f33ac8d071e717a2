// A compiled constraint function: a flat tape of scalar float64 operations over the inputs end_effector (3)
// and keypoints (K×3, row-major), evaluated with NumPy's semantics, with its exact gradient by a reverse sweep.
// The tape is const and shared; each thread owns a Workspace. Evaluation never throws and never allocates.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rekep::lang {

// One scalar operation; operands index the value array (inputs first, then constants, then the nodes).
struct TapeNode {
  std::uint8_t op;
  std::int32_t a, b, c;
};

// Which keypoints' objects are held, indexed by keypoint (non-zero = held); indices past the end are not held.
// get_grasping_cost_by_keypoint_idx(i) evaluates to 0 when held[i], else 1.
using GraspState = std::span<const char>;

class Workspace;

class Tape {
 public:
  int num_keypoints() const { return k_; }                 // K the tape was compiled for
  int num_inputs() const { return 3 + 3 * k_; }            // end_effector (3) then keypoints (3K)
  std::size_t num_nodes() const { return nodes_.size(); }  // operations executed per evaluation
  std::size_t workspace_size() const { return static_cast<std::size_t>(num_inputs()) + consts_.size() + nodes_.size(); }
  bool depends_on_end_effector() const { return dep_ee_; }
  bool depends_on_keypoints() const { return dep_kp_; }
  bool depends_on_grasp() const { return dep_grasp_; }
  // Constant inside an optimisation over end-effector and keypoints (e.g. the grasp-only path constraints).
  bool is_constant_in_inputs() const { return !dep_ee_ && !dep_kp_; }

  // Value of the function. end_effector: 3 doubles [m]; keypoints: 3K doubles, row i = keypoint i [m].
  // NaN/inf propagate as values. Returns NaN if `ws` is smaller than workspace_size().
  double value(const double* end_effector, const double* keypoints, GraspState held, Workspace& ws) const noexcept;
  // Value and exact gradient: d_end_effector (3) and d_keypoints (3K), both overwritten.
  double gradient(const double* end_effector, const double* keypoints, GraspState held, Workspace& ws,
                  double* d_end_effector, double* d_keypoints) const noexcept;

  // Human-readable listing of the tape (one operation a line), for `rekep check --tape` and debugging.
  std::string listing() const;

 private:
  friend struct TapeBuilder;
  int k_ = 0;
  std::int32_t out_ = 0;  // value slot of the result
  bool dep_ee_ = false, dep_kp_ = false, dep_grasp_ = false;
  std::vector<double> consts_;
  std::vector<TapeNode> nodes_;
  void forward(const double* ee, const double* kp, GraspState held, double* v) const noexcept;
};

// Caller-owned scratch memory for evaluating tapes: one per thread, sized once for the largest tape.
class Workspace {
 public:
  Workspace() = default;
  explicit Workspace(std::size_t size) { reserve(size); }
  void reserve(std::size_t size) {
    if (v_.size() < size) {
      v_.resize(size);
      adj_.resize(size);
    }
  }
  std::size_t size() const { return v_.size(); }

 private:
  friend class Tape;
  std::vector<double> v_, adj_;
};

}  // namespace rekep::lang
