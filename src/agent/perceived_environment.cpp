#include "agent/perceived_environment.hpp"

namespace rekep::agent {

PerceivedEnvironment::PerceivedEnvironment(Environment& inner, const Config& config) : inner_(inner) {
  if (config.main.keypoint_source == KeypointSource::tracker) {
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
  if (tracker_) tracker_->initialize(snapped, views(true).tracked);
  return snapped;
}

Observation PerceivedEnvironment::observe() {
  Observation obs = inner_.observe();
  if (!tracker_ && !fusion_) return obs;
  const Views v = views(tracker_.has_value());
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
