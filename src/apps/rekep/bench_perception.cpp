// `rekep bench perception`: keypoint proposal (640×480, ~10 masks), keypoint tracker (2 cameras 320×240,
// features given) and depth fusion into the 1 cm ESDF (2 cameras 320×240), on synthetic table-top scenes.
// Backbones are excluded: features are computed before the clock starts. Single thread.
// The rigid tracker (keypoint_tracker.method rigid): rate on 2 cameras at 320×240 and 640×480 while the pen is
// pushed 4 mm and 2° a frame; `--run-log DIR/log.jsonl` (repeatable) adds its error over recorded runs (the
// "track" events a vision run writes: mean / p95 / max per keypoint, mm).
#include <algorithm>
#include <array>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>

#include "bench.hpp"
#include "commands.hpp"
#include "math/bounds.hpp"
#include "perception/depth_fusion.hpp"
#include "perception/features.hpp"
#include "perception/proposal.hpp"
#include "perception/rigid_tracker.hpp"
#include "perception/synthetic_scene.hpp"
#include "perception/tracker.hpp"

namespace rekep::app {

namespace {

using perception::Primitive;

// Table, pen, holder and seven more objects: ten masks in the front camera.
perception::SyntheticScene bench_scene() {
  using S = Primitive::Shape;
  perception::SyntheticScene s;
  auto add = [&](S shape, int id, Eigen::Vector3d at, Eigen::Vector3d size, cv::Vec3b colour, double yaw = 0) {
    Primitive p;
    p.shape = shape;
    p.object = id;
    p.world_from_local = Eigen::Translation3d(at) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    p.size = size;
    p.colour = colour;
    s.primitives.push_back(p);
  };
  add(S::box, 0, {-0.2, 0.0, 0.68}, {0.45, 0.85, 0.02}, {150, 110, 70});
  add(S::cylinder, 1, {-0.3, -0.15, 0.712}, {0.012, 0, 0.08}, {40, 60, 200});
  s.primitives.back().world_from_local =
      Eigen::Translation3d(-0.3, -0.15, 0.712) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX());
  add(S::cylinder, 2, {-0.3, 0.15, 0.75}, {0.045, 0, 0.05}, {60, 170, 80});
  add(S::box, 3, {-0.12, 0.0, 0.73}, {0.03, 0.05, 0.03}, {200, 50, 50}, 0.4);
  add(S::sphere, 4, {-0.05, 0.25, 0.74}, {0.04, 0, 0}, {230, 230, 60});
  add(S::box, 5, {-0.38, -0.35, 0.74}, {0.04, 0.06, 0.04}, {40, 200, 200}, -0.3);
  add(S::cylinder, 6, {-0.1, -0.3, 0.76}, {0.03, 0, 0.06}, {200, 80, 200});
  add(S::sphere, 7, {-0.4, 0.35, 0.73}, {0.03, 0, 0}, {250, 140, 30});
  add(S::box, 8, {0.0, 0.1, 0.72}, {0.05, 0.02, 0.02}, {120, 120, 250}, 1.0);
  add(S::cylinder, 9, {-0.2, 0.4, 0.74}, {0.025, 0, 0.04}, {250, 250, 250});
  add(S::box, 10, {-0.05, -0.3, 0.92}, {0.04, 0.04, 0.12}, {90, 90, 90});  // the robot arm
  return s;
}

// A DINOv2 ViT-S/14-shaped feature map (patch grid of the image, 384 channels) with smooth random content.
perception::FeatureMap patch_features(int width, int height, unsigned seed) {
  perception::FeatureMap m;
  m.image_width = width;
  m.image_height = height;
  m.grid_width = width / 14;
  m.grid_height = height / 14;
  m.dim = 384;
  std::mt19937 rng(seed);
  std::normal_distribution<float> n;
  m.grid.resize(std::size_t(m.cells()) * m.dim);
  for (float& x : m.grid) x = n(rng);
  return m;
}

template <class F>
std::vector<double> time_ms(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  return t;
}

// Rigid tracker updates per second (median) on two cameras of `width` × `height`, every `stride`-th pixel: the
// pen (object 1) pushed 4 mm and 2° about z a frame, back and forth over 8 pre-rendered frames.
double rigid_tracker_hz(const perception::SyntheticScene& scene, const Eigen::Isometry3d cams[2], int width, int height,
                        int stride, int reps) {
  const perception::Intrinsics k = perception::Intrinsics::from_fovy(width, height, 0.9);
  std::vector<std::array<perception::RenderedView, 2>> seq;
  perception::SyntheticScene moving = scene;
  const Eigen::Vector3d c = moving.primitives[1].world_from_local.translation();
  for (int f = 0; f < 8; ++f) {
    const Eigen::Isometry3d step = Eigen::Translation3d(c + Eigen::Vector3d(0.004 * f, 0, 0)) *
                                   Eigen::AngleAxisd(0.035 * f, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-c);
    moving.primitives[1].world_from_local = step * scene.primitives[1].world_from_local;
    seq.push_back({moving.render("front", k, cams[0]), moving.render("side", k, cams[1])});
  }
  math::Points3 kps(6, 3);
  kps << c.x(), c.y() - 0.07, c.z(), c.x(), c.y() + 0.07, c.z(), -0.3, 0.15, 0.70, -0.255, 0.15, 0.80, -0.12, 0.0, 0.76,
      -0.05, 0.25, 0.78;
  const std::vector<int> groups{1, 1, 2, 2, 3, 4};
  perception::RigidTrackerConfig cfg;
  cfg.pixel_stride = stride;
  perception::RigidTracker tracker(
      cfg, Eigen::AlignedBox3d(Eigen::Vector3d(-0.7, -0.8, 0.4), Eigen::Vector3d(0.3, 0.8, 1.3)));
  auto frames = [&](int i) {
    const auto& v = seq[std::size_t(i)];
    return std::vector<const perception::CameraFrame*>{&v[0].frame, &v[1].frame};
  };
  tracker.initialize(kps, groups, frames(0), {});
  int at = 0, dir = 1;
  const auto t = time_ms(std::max(reps, 16), [&] {
    if (at + dir < 0 || at + dir >= int(seq.size())) dir = -dir;
    at += dir;
    tracker.update(frames(at), {});
  });
  return 1e3 / median(t);
}

// The "track" events of run logs: per keypoint every error (mm), and every error of a keypoint the tracker
// reported found (the ones held at their last estimate while lost left out).
struct TrackErrors {
  std::vector<std::vector<double>> per;
  std::vector<double> found;
};

TrackErrors track_errors(const std::vector<std::string>& logs) {
  TrackErrors out;
  std::vector<std::vector<double>>& per = out.per;
  for (const std::string& path : logs) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument("--run-log: '" + path + "' cannot be read");
    std::string line;
    int events = 0;
    while (std::getline(in, line)) {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (j.value("event", "") != "track") continue;
      ++events;
      const auto& e = j.at("error_mm");
      const nlohmann::json found = j.value("found", nlohmann::json::array());
      if (per.size() < e.size()) per.resize(e.size());
      for (std::size_t i = 0; i < e.size(); ++i) {
        if (!e[i].is_number()) continue;
        per[i].push_back(e[i].get<double>());
        if (i < found.size() && found[i].is_boolean() && found[i].get<bool>()) out.found.push_back(per[i].back());
      }
    }
    if (events == 0)
      throw std::invalid_argument("--run-log: '" + path + "' has no \"track\" events (run with configs/vision.yaml)");
  }
  return out;
}

}  // namespace

void add_perception_bench(BenchRegistry& r) {
  auto reps = std::make_shared<int>(10);
  auto logs = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd =
      r.add("perception", "keypoint proposal (ms), tracker (Hz) and depth fusion (Hz), synthetic scenes", [reps, logs] {
        const perception::SyntheticScene scene = bench_scene();
        const Eigen::Isometry3d front = perception::look_at({0.35, 0.0, 1.35}, {-0.25, 0.0, 0.70});
        const Eigen::Isometry3d side = perception::look_at({-0.25, 0.75, 1.25}, {-0.25, 0.0, 0.72});
        const Eigen::AlignedBox3d workspace(math::kReferenceBoundsMin, math::kReferenceBoundsMax);
        const int n = std::max(1, *reps);

        // Proposal on the 640×480 VLM view, robot masked out, with built-in and with DINOv2-shaped features.
        const perception::RenderedView vlm =
            scene.render("vlm", perception::Intrinsics::from_fovy(640, 480, 0.9), front);
        const auto masks = perception::masks_from_segmentation(vlm.frame.segmentation, {10});
        const perception::FeatureMap builtin = perception::BuiltinFeatures().extract(vlm.frame);
        const perception::FeatureMap dino = patch_features(640, 480, 1);
        const perception::KeypointProposer proposer;
        int keypoints = 0;
        const auto t_builtin = time_ms(
            n, [&] { keypoints = int(proposer.propose(vlm.frame, builtin, masks, workspace).keypoints.size()); });
        const auto t_dino = time_ms(n, [&] { proposer.propose(vlm.frame, dino, masks, workspace); });
        const auto t_features = time_ms(n, [&] { perception::BuiltinFeatures().extract(vlm.frame); });

        // Tracker: 10 keypoints, 2 cameras at 320×240.
        const perception::Intrinsics small = perception::Intrinsics::from_fovy(320, 240, 0.9);
        const perception::RenderedView views[2] = {scene.render("front", small, front),
                                                   scene.render("side", small, side)};
        math::Points3 kps(10, 3);
        for (int i = 0; i < 10; ++i) {
          const Primitive& p = scene.primitives[std::size_t(1 + i % 9)];
          kps.row(i) = (p.world_from_local.translation() +
                        Eigen::Vector3d(0, 0, p.shape == Primitive::Shape::box ? p.size.z() : 0.0))
                           .transpose();
        }
        double tracker_builtin_hz = 0, tracker_hz = 0;
        {
          const perception::FeatureMap f[2] = {perception::BuiltinFeatures().extract(views[0].frame),
                                               perception::BuiltinFeatures().extract(views[1].frame)};
          const std::vector<perception::TrackedView> tv = {{&views[0].frame, &f[0]}, {&views[1].frame, &f[1]}};
          perception::KeypointTracker tracker;
          tracker.initialize(kps, tv);
          tracker.update(tv);
          tracker_builtin_hz = 1e3 / median(time_ms(n, [&] { tracker.update(tv); }));
        }
        {
          const perception::FeatureMap f[2] = {patch_features(320, 240, 2), patch_features(320, 240, 3)};
          const std::vector<perception::TrackedView> tv = {{&views[0].frame, &f[0]}, {&views[1].frame, &f[1]}};
          perception::KeypointTracker tracker;
          tracker.initialize(kps, tv);
          tracker.update(tv);
          tracker_hz = 1e3 / median(time_ms(n, [&] { tracker.update(tv); }));
        }

        const Eigen::Isometry3d cams[2] = {front, side};
        const double rigid_320 = rigid_tracker_hz(scene, cams, 320, 240, 1, n);
        const double rigid_640 = rigid_tracker_hz(scene, cams, 640, 480, 2, n);
        const double rigid_640_full = rigid_tracker_hz(scene, cams, 640, 480, 1, n);

        // Depth fusion: occupancy + exact EDT over the reference's workspace at 1 cm, robot masked.
        const scene::GridSpec grid = scene::GridSpec::covering(workspace.min(), workspace.max(), 0.01);
        perception::DepthFusion fusion(grid);
        const std::vector<const perception::CameraFrame*> frames = {&views[0].frame, &views[1].frame};
        fusion.esdf(frames, {10});
        const auto t_occ = time_ms(n, [&] { fusion.fuse(frames, {10}); });
        const auto t_fusion = time_ms(n, [&] { fusion.esdf(frames, {10}); });
        const scene::Esdf fused = fusion.esdf(frames, {10});
        const scene::Esdf truth =
            scene::Esdf::from_function(grid, [&](const Eigen::Vector3d& p) { return scene.signed_distance(p, {10}); });
        double err = 0;
        long count = 0;
        for (std::size_t i = 0; i < truth.values().size(); ++i)
          if (std::abs(truth.values()[i]) <= 0.15) {
            err += std::abs(fused.values()[i] - truth.values()[i]);
            ++count;
          }
        err /= double(std::max(1L, count));

        BenchReport rep;
        rep.figures = {{"proposal_ms", median(t_builtin)},
                       {"proposal_dinov2_shaped_ms", median(t_dino)},
                       {"builtin_features_ms", median(t_features)},
                       {"proposal_masks", int(masks.size())},
                       {"proposal_keypoints", keypoints},
                       {"tracker_hz", tracker_hz},
                       {"tracker_builtin_hz", tracker_builtin_hz},
                       {"fusion_hz", 1e3 / median(t_fusion)},
                       {"fusion_occupancy_ms", median(t_occ)},
                       {"fusion_esdf_mae_mm", 1e3 * err},
                       {"fusion_voxels", grid.size()},
                       {"rigid_tracker_320_hz", rigid_320},
                       {"rigid_tracker_640_stride2_hz", rigid_640},
                       {"rigid_tracker_640_hz", rigid_640_full}};
        std::ostringstream t;
        t << std::fixed << std::setprecision(1);
        t << "proposal 640x480, " << masks.size() << " masks, built-in features   " << median(t_builtin) << " ms (p95 "
          << percentile(t_builtin, 95) << "), " << keypoints << " keypoints\n"
          << "proposal 640x480, DINOv2-shaped 45x34x384 features   " << median(t_dino) << " ms\n"
          << "built-in features 640x480 (the backbone, excluded)   " << median(t_features) << " ms\n"
          << "tracker 2 cameras 320x240, 10 keypoints, 384-d patches " << tracker_hz << " Hz\n"
          << "tracker 2 cameras 320x240, 10 keypoints, built-in 9-d  " << tracker_builtin_hz << " Hz\n"
          << "fusion 2 cameras 320x240 -> 1 cm ESDF " << grid.shape.x() << "x" << grid.shape.y() << "x"
          << grid.shape.z() << "  " << 1e3 / median(t_fusion) << " Hz (occupancy " << median(t_occ) << " ms)\n"
          << "fusion ESDF mean |error| within 15 cm of surfaces      " << 1e3 * err << " mm\n"
          << "rigid tracker 2 cameras 320x240 (every pixel), 4 objects " << rigid_320 << " Hz\n"
          << "rigid tracker 2 cameras 640x480 (every 2nd pixel)        " << rigid_640 << " Hz\n"
          << "rigid tracker 2 cameras 640x480 (every pixel)            " << rigid_640_full << " Hz\n";
        if (!logs->empty()) {
          const TrackErrors errors = track_errors(*logs);
          const std::vector<std::vector<double>>& per = errors.per;
          nlohmann::json rows = nlohmann::json::array();
          std::vector<double> all;
          t << "tracked-keypoint error over " << logs->size() << " run log(s), mm: keypoint  mean  p95  max\n";
          for (std::size_t i = 0; i < per.size(); ++i) {
            const std::vector<double>& e = per[i];
            all.insert(all.end(), e.begin(), e.end());
            double mean = 0;
            for (double x : e) mean += x / double(e.size());
            const double mx = e.empty() ? 0.0 : *std::max_element(e.begin(), e.end());
            rows.push_back({{"mean_mm", mean}, {"p95_mm", percentile(e, 95)}, {"max_mm", mx}, {"samples", e.size()}});
            t << "  " << i << "  " << mean << "  " << percentile(e, 95) << "  " << mx << "\n";
          }
          double mean = 0;
          for (double x : all) mean += x / double(all.size());
          t << "  all  " << mean << "  " << percentile(all, 95) << "  "
            << (all.empty() ? 0.0 : *std::max_element(all.begin(), all.end())) << "\n"
            << "  found (the updates in which the tracker found the keypoint): p95 " << percentile(errors.found, 95)
            << " over " << errors.found.size() << "\n";
          rep.figures["track_error_mm"] = rows;
          rep.figures["track_error_found_p95_mm"] = percentile(errors.found, 95);
          rep.figures["track_error_p95_mm"] = percentile(all, 95);
          rep.figures["track_error_mean_mm"] = mean;
        }
        rep.table = t.str();
        return rep;
      });
  cmd->add_option("--reps", *reps, "repetitions per figure (median reported)");
  cmd->add_option("--run-log", *logs, "a vision run's log.jsonl (repeatable): the tracker's error over it");
}

}  // namespace rekep::app
