#include "agent/perceived_environment.hpp"

#include <algorithm>
#include <cmath>

#include "math/statistics.hpp"

namespace rekep::agent {

PerceivedEnvironment::PerceivedEnvironment(Environment& inner, const Config& config) : inner_(inner) {
  if (config.main.keypoint_source == KeypointSource::tracker &&
      config.keypoint_tracker.method == perception::TrackerMethod::rigid) {
    const Workspace w = inner_.workspace();
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(config.fusion.grid_padding);
    // Objects rest below the end-effector box's floor (on the table): the region reaches down by 0.3 m.
    rigid_.emplace(config.keypoint_tracker.rigid,
                   Eigen::AlignedBox3d(w.min - pad - Eigen::Vector3d(0, 0, 0.3), w.max + pad));
  } else if (config.main.keypoint_source == KeypointSource::tracker) {
    extractor_ = perception::make_feature_extractor(config.features);
    tracker_.emplace(config.keypoint_tracker);
  }
  if (config.main.esdf_source == EsdfSource::fused) {
    const Workspace w = inner_.workspace();
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(config.fusion.grid_padding);
    fusion_.emplace(scene::GridSpec::covering(w.min - pad, w.max + pad, config.main.sdf_voxel_size), config.fusion);
  }
}

PerceivedEnvironment::Views PerceivedEnvironment::views(bool with_features) const {
  Views v;
  v.frames = inner_.capture();
  if (!with_features) return v;
  v.features.reserve(v.frames.size());  // TrackedView points into both vectors: no reallocation after this
  for (const perception::CameraFrame& f : v.frames) v.features.push_back(extractor_->extract(f));
  for (std::size_t i = 0; i < v.frames.size(); ++i) v.tracked.push_back({&v.frames[i], &v.features[i]});
  return v;
}

math::Points3 PerceivedEnvironment::register_keypoints(const math::Points3& keypoints) {
  const math::Points3 snapped = inner_.register_keypoints(keypoints);
  if (fusion_) fusion_->forget();  // a new scene: what an earlier run saw free says nothing
  if (tracker_) tracker_->initialize(snapped, views(true).tracked);
  if (rigid_) {
    const Observation truth = inner_.observe();
    const std::vector<perception::CameraFrame> frames = inner_.capture();
    std::vector<const perception::CameraFrame*> ptrs;
    for (const perception::CameraFrame& f : frames) ptrs.push_back(&f);
    std::vector<perception::ArmPrior> arms = arm_priors(truth);
    rigid_->initialize(snapped, truth.keypoint_object, ptrs, arms);
    errors_mm_.assign(std::size_t(snapped.rows()), {});
    found_errors_mm_.clear();
    last_found_ = rigid_->result().found;
    lost_events_ = 0;
  }
  return snapped;
}

std::vector<perception::ArmPrior> PerceivedEnvironment::arm_priors(const Observation& obs) {
  std::vector<perception::ArmPrior> arms;
  for (const ArmState& a : obs.arms) {
    perception::ArmPrior p;
    p.ee = Eigen::Isometry3d(a.ee_pose.matrix());
    p.held_group = a.held_object;
    arms.push_back(p);
  }
  return arms;
}

const perception::RigidTrackResult& PerceivedEnvironment::track_rigid(
    const Observation& truth, const std::vector<perception::CameraFrame>& frames) {
  std::vector<const perception::CameraFrame*> ptrs;
  for (const perception::CameraFrame& f : frames) ptrs.push_back(&f);
  const perception::RigidTrackResult& r = rigid_->update(ptrs, arm_priors(truth));
  // Measured against the wrapped environment's keypoints (ground truth in simulation); never fed back.
  nlohmann::json err = nlohmann::json::array(), found = nlohmann::json::array(), kps = nlohmann::json::array();
  const bool comparable = truth.keypoints.rows() == r.positions.rows();
  for (Eigen::Index i = 0; i < r.positions.rows(); ++i) {
    const double e = comparable ? 1000.0 * (r.positions.row(i) - truth.keypoints.row(i)).norm() : NAN;
    if (comparable) errors_mm_[std::size_t(i)].push_back(e);
    if (comparable && r.found[std::size_t(i)]) found_errors_mm_.push_back(e);
    err.push_back(e);
    found.push_back(bool(r.found[std::size_t(i)]));
    kps.push_back({r.positions(i, 0), r.positions(i, 1), r.positions(i, 2)});
    if (r.found[std::size_t(i)] != last_found_[std::size_t(i)]) {
      const bool now = r.found[std::size_t(i)];
      lost_events_ += now ? 0 : 1;
      if (log_) {
        std::string why;
        for (const perception::GroupTrack& g : r.groups)
          if (i < Eigen::Index(truth.keypoint_object.size()) && g.group == truth.keypoint_object[std::size_t(i)])
            why = perception::to_string(g.status);
        log_->append({{"event", now ? "keypoint_found" : "keypoint_lost"},
                      {"time", truth.time},
                      {"keypoint", i},
                      {"status", why}});
      }
      last_found_[std::size_t(i)] = now;
    }
  }
  if (log_) {
    nlohmann::json groups = nlohmann::json::array();
    for (const perception::GroupTrack& g : r.groups)
      groups.push_back({{"group", g.group},
                        {"status", perception::to_string(g.status)},
                        {"fitness", g.fitness},
                        {"visible", g.visible},
                        {"model_points", g.model_points}});
    log_->append({{"event", "track"},
                  {"time", truth.time},
                  {"keypoints", kps},
                  {"found", found},
                  {"error_mm", err},
                  {"groups", groups}});
  }
  return r;
}

ActionReport PerceivedEnvironment::execute(const Action& action) {
  const ActionReport report = inner_.execute(action);
  if (rigid_) track_rigid(inner_.observe(), inner_.capture());
  return report;
}

void PerceivedEnvironment::sleep(double seconds) {
  inner_.sleep(seconds);
  if (rigid_) track_rigid(inner_.observe(), inner_.capture());
}

nlohmann::json PerceivedEnvironment::tracking_report() const {
  if (!rigid_) return nullptr;
  nlohmann::json per = nlohmann::json::array();
  std::vector<double> all;
  for (const std::vector<double>& e : errors_mm_) {
    all.insert(all.end(), e.begin(), e.end());
    double mean = 0;
    for (double x : e) mean += x / double(e.size());
    per.push_back({{"mean_mm", e.empty() ? 0.0 : mean},
                   {"p95_mm", math::percentile(e, 95)},
                   {"max_mm", e.empty() ? 0.0 : *std::max_element(e.begin(), e.end())}});
  }
  double mean = 0;
  for (double x : all) mean += x / double(all.size());
  return {{"updates", errors_mm_.empty() ? 0 : errors_mm_[0].size()},
          {"mean_mm", all.empty() ? 0.0 : mean},
          {"p95_mm", math::percentile(all, 95)},
          {"found_p95_mm", math::percentile(found_errors_mm_, 95)},
          {"max_mm", all.empty() ? 0.0 : *std::max_element(all.begin(), all.end())},
          {"per_keypoint", per},
          {"lost_events", lost_events_}};
}

Observation PerceivedEnvironment::observe() {
  Observation obs = inner_.observe();
  if (!tracker_ && !fusion_ && !rigid_) return obs;
  const Views v = views(tracker_.has_value());
  if (rigid_) {
    const perception::RigidTrackResult& r = track_rigid(obs, v.frames);
    obs.keypoints = r.positions;
    obs.keypoint_valid = r.found;
  }
  if (tracker_ && tracker_->size() == obs.keypoints.rows()) {
    const perception::TrackResult& r = tracker_->update(v.tracked);
    obs.keypoints = r.positions;
    obs.keypoint_valid = r.found;
  }
  if (fusion_) {
    std::vector<const perception::CameraFrame*> frames;
    for (const perception::CameraFrame& f : v.frames) frames.push_back(&f);
    std::vector<int> excluded{perception::kRobotSegment};
    for (const ArmState& a : obs.arms)
      if (a.held_object >= 0) excluded.push_back(a.held_object);
    obs.esdf = std::make_shared<const scene::Esdf>(fusion_->esdf(frames, excluded));
  }
  return obs;
}

}  // namespace rekep::agent
