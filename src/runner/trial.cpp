#include "runner/trial.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "agent/agent.hpp"
#include "agent/perceived_environment.hpp"
#include "config/config.hpp"
#include "lang/program.hpp"
#include "perception/proposal.hpp"
#include "report/report.hpp"
#include "runner/data_path.hpp"
#include "runner/keypoints.hpp"
#include "sim/mujoco_env.hpp"
#include "vlm/generator.hpp"
#include "vlm/validate.hpp"

namespace fs = std::filesystem;

namespace rekep::runner {

Config task_config(const sim::Task& task, const std::string& user_file) {
  Config cfg = task.config_yaml.empty()
                   ? Config{}
                   : config::load_yaml(task.config_yaml, (task.dir / "task.yaml").string() + " (section config)");
  return config::load_file_if_given(user_file, std::move(cfg));
}

World make_world(const sim::Task& task, const Config& cfg) {
  World w;
  w.planner_ik = sim::make_panda_iks(task, cfg.ik);
  w.env = sim::make_panda_env(task, cfg.env, cfg.ik);
  return w;
}

TaskProposal propose_on_task(const sim::Task& task, std::optional<std::uint64_t> seed, const Config& cfg) {
  const auto extractor = perception::make_feature_extractor(cfg.features);  // fails early on a bad model
  auto env = make_world(task, cfg).env;
  env->reset(seed);
  auto frames = env->capture({task.vlm_camera});
  if (frames.empty()) throw std::runtime_error("task '" + task.name + "': the VLM camera rendered no frame");
  TaskProposal t;
  t.frame = std::move(frames[0]);
  t.features = extractor->name();
  t.num_arms = env->num_arms();
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const perception::FeatureMap features = extractor->extract(t.frame);
  const auto t1 = clock::now();
  t.proposal = perception::KeypointProposer(cfg.keypoint_proposer)
                   .propose(t.frame, features, perception::masks_from_segmentation(t.frame.segmentation),
                            Eigen::AlignedBox3d(task.workspace_min, task.workspace_max));
  t.features_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  t.proposal_ms = std::chrono::duration<double, std::milli>(clock::now() - t1).count();
  if (t.proposal.keypoints.empty())
    throw std::runtime_error("task '" + task.name + "': keypoint proposal found no keypoint in camera '" +
                             t.frame.camera + "'");
  return t;
}

vlm::Query task_query(const sim::Task& task, std::optional<std::uint64_t> seed, const Config& cfg,
                      const std::string& instruction) {
  const TaskProposal t = propose_on_task(task, seed, cfg);
  vlm::Query q;
  q.instruction = instruction.empty() ? task.instruction : instruction;
  q.overlay = t.proposal.overlay;
  q.keypoints = t.proposal.positions();
  q.num_arms = t.num_arms;
  return q;
}

std::string generate_program(const vlm::Query& q, const Config& cfg, const std::string& out, bool quiet) {
  vlm::ClientOptions client = vlm::client_options(cfg.constraint_generator);
  if (!quiet) {
    client.progress = vlm::stderr_progress();
    client.notice = [](const std::string& line) { std::cerr << "\nrekep: " << line << "\n"; };
    std::cerr << "rekep: asking " << client.model << " at " << client.base_url << " (" << q.keypoints.rows()
              << " keypoints)\n";
  }
  const vlm::ConstraintGenerator generator(cfg.constraint_generator, vlm::ChatClient(client),
                                           vlm::lang_validator(static_cast<int>(q.keypoints.rows()), q.num_arms));
  const vlm::Generation g = generator.generate(q, out);
  if (!g.valid) {
    std::string errors;
    for (const std::string& e : g.rounds.back().errors) errors += "\n  " + e;
    throw std::runtime_error("the answer is still invalid after " + std::to_string(g.rounds.size() - 1) +
                             " repair round(s); everything is recorded in " + out + ":" + errors);
  }
  return g.answer;
}

void check_disturbances(const sim::Task& task, int stage) {
  // A run asked to be disturbed must not pass undisturbed and be counted as a disturbed success.
  for (const sim::Disturbance& d : task.disturbances)
    if (stage <= 0 || d.stage == stage) return;
  throw std::invalid_argument("--disturb: task '" + task.name + "' (" + (task.dir / "task.yaml").string() +
                              ") defines no disturbance" +
                              (stage > 0 ? " in stage " + std::to_string(stage) : std::string(" (no `disturbances`)")));
}

std::string program_text(const lang::Program& program) {
  std::string text;
  for (const std::string& c : program.comments) text += "# " + c + "\n";
  for (int s = 0; s < program.num_stages; ++s)
    for (int a = 0; a < program.num_arms; ++a) {
      const lang::ArmStage& st = program.at(s, a);
      text += "\n# ---- stage " + std::to_string(s + 1) +
              (program.num_arms > 1 ? (a == 0 ? ", left arm" : ", right arm") : std::string()) + ": grasp keypoint " +
              std::to_string(st.grasp_keypoint) + ", release keypoint " + std::to_string(st.release_keypoint) +
              " (-1 = none)\n";
      for (const auto* list : {&st.subgoal, &st.path})
        for (const lang::Constraint& c : *list) text += c.source + (c.source.ends_with('\n') ? "" : "\n");
    }
  return text;
}

namespace {

// For a failed criterion: how the program's sub-goals stood when their stages ended. All within the loop's
// re-check tolerance means the loop brought about what the program asked, so the program's constraints (or a
// motion between its sub-goals) missed the criterion; otherwise the stage that ended short of its sub-goal.
std::string subgoals_at_end(const agent::Summary& s, const Config& cfg) {
  int stage = 0;
  double worst = -1.0;
  for (std::size_t i = 0; i < s.subgoal_at_end.size(); ++i)
    if (!std::isnan(s.subgoal_at_end[i]) && s.subgoal_at_end[i] > worst) {
      worst = s.subgoal_at_end[i];
      stage = int(i) + 1;
    }
  if (stage == 0) return "";
  const double tolerance = cfg.main.subgoal_recheck_tolerance;
  std::ostringstream o;
  o << std::setprecision(3);
  if (worst <= tolerance)
    o << " (every stage ended with its sub-goal constraints within " << tolerance << "; the largest violation " << worst
      << ", stage " << stage << ")";
  else
    o << " (stage " << stage << " ended with a sub-goal constraint violated by " << worst << ", over " << tolerance
      << ")";
  return o.str();
}

}  // namespace

agent::Summary run_trial(const TrialRequest& request) {
  TrialRequest r = request;
  sim::Task task = sim::load_task(resolve_task_dir(r.task));
  if (r.disturb) check_disturbances(task, r.disturb_stage);
  if (!r.disturb) task.disturbances.clear();
  if (r.disturb_stage > 0)
    std::erase_if(task.disturbances, [&](const sim::Disturbance& d) { return d.stage != r.disturb_stage; });
  Config cfg = task_config(task, r.config_file);
  // The task's workspace is the run's (the reference's bounds_min/max are per task).
  cfg.main.bounds_min = task.workspace_min;
  cfg.main.bounds_max = task.workspace_max;

  if (r.auto_program) {
    if (!r.program.empty()) throw std::invalid_argument("auto mode asks the VLM for the program: give no program");
    fs::create_directories(r.out);
    r.program = (fs::path(r.out) / "program").string();
    vlm::client_options(cfg.constraint_generator);  // no key: fail before rendering
    generate_program(task_query(task, r.seed, cfg), cfg, r.program, r.quiet);
  }
  const std::string program_path = r.program.empty() ? task.program.string() : r.program;
  if (program_path.empty() || !fs::exists(program_path))
    throw std::invalid_argument("no constraint program: '" + program_path + "' does not exist (pass --program)");
  const auto world_keypoints = folder_keypoints(program_path);
  const int k = world_keypoints ? static_cast<int>(world_keypoints->rows()) : static_cast<int>(task.keypoints.size());
  const lang::Program program = lang::load_program(program_path, k);

  World world = make_world(task, cfg);
  sim::MujocoEnv& env = *world.env;
  env.reset(r.seed);
  // The loop sees the world through the tracker / depth fusion when the config asks (main.keypoint_source,
  // main.esdf_source); by default through the simulator's ground truth.
  const KeypointChoice choice = choose_keypoints(env, world_keypoints);
  if (!choice.notice.empty()) std::cerr << "rekep: " << program_path << ": " << choice.notice << "\n";
  agent::PerceivedEnvironment perceived(env, cfg);
  const math::Points3 kp = perceived.register_keypoints(choice.positions);

  agent::RunLog log(r.out);
  perceived.set_log(&log);
  if (world_keypoints)
    log.append({{"event", "keypoints"},
                {"source", KeypointChoice::name(choice.source)},
                {"folder_distance", choice.folder_distance},
                {"notice", choice.notice}});
  {
    std::ofstream c(fs::path(r.out) / "config.yaml");
    c << config::dump_yaml(cfg);
    std::ofstream p(fs::path(r.out) / "program.txt");
    p << program_text(program);
  }
  // The keypoint overlay of the VLM camera, as the VLM would see it.
  {
    const auto frames = env.capture({task.vlm_camera});
    if (!frames.empty()) {
      std::vector<perception::Keypoint> marks;
      for (Eigen::Index i = 0; i < kp.rows(); ++i) {
        perception::Keypoint m;
        m.position = kp.row(i).transpose();
        const Eigen::Vector3d c = frames[0].world_from_camera.inverse() * m.position;
        const auto& in = frames[0].intrinsics;
        m.pixel = Eigen::Vector2i(int(std::lround(in.fx * c.x() / c.z() + in.cx)),
                                  int(std::lround(in.fy * c.y() / c.z() + in.cy)));
        marks.push_back(m);
      }
      cv::Mat bgr;
      cv::cvtColor(perception::draw_keypoint_overlay(frames[0].rgb, marks), bgr, cv::COLOR_RGB2BGR);
      cv::imwrite((fs::path(r.out) / "overlay.png").string(), bgr);
    }
  }
  sim::VideoFile video;
  if (r.video) {
    video = env.start_video(fs::path(r.out) / "video.mp4");
    if (!r.quiet || video.codec != "avc1")  // a fallback is said even when quiet
      std::cerr << "rekep: video " << video.path.string() << ": " << video.note << "\n";
  }

  // Stills of the record camera at the stage boundaries (each stage entered, and the end) for the report's strip
  // of frames: frames/<n>.jpg at half the video's size, each a line of frames/frames.jsonl. Rendered from a copy
  // of the state, so they leave the run as it is; one that cannot be written is said and the run goes on.
  fs::create_directories(fs::path(r.out) / "frames");
  std::ofstream stills_index(fs::path(r.out) / "frames" / "frames.jsonl");
  int stills = 0;
  const auto still = [&](int stage, const std::string& at) {
    const std::string file = "frames/" + std::to_string(++stills) + ".jpg";
    try {
      env.save_still(fs::path(r.out) / file, std::max(1, cfg.env.video_width / 2),
                     std::max(1, cfg.env.video_height / 2));
      stills_index << nlohmann::json{{"file", file}, {"stage", stage}, {"time", env.time()}, {"at", at}}.dump() << "\n"
                   << std::flush;
    } catch (const std::exception& e) {
      std::cerr << "rekep: no still at " << at << ": " << e.what() << "\n";
    }
  };
  agent::Agent agent(perceived, program, world.planner_ik, cfg);
  agent.on_stage = [&env, &still](int s) {
    env.set_stage(s);
    still(s, "stage " + std::to_string(s));
  };
  if (!r.quiet) agent.on_progress = [](const std::string& line) { std::cerr << "rekep: " << line << "\n"; };
  agent::Summary s = agent.run(log);
  still(s.stages_visited.empty() ? 0 : s.stages_visited.back(), "end");
  if (r.video) env.stop_video();
  const sim::SuccessReport sr = env.check_success();
  s.success = s.completed && sr.success;
  s.tracking = perceived.tracking_report();
  if (s.completed && !sr.success) s.failure = "task criterion not met: " + sr.message + subgoals_at_end(s, cfg);
  s.task = task.name;
  s.instruction = task.instruction;
  for (const sim::ConditionReport& c : sr.conditions) {
    nlohmann::json measured = nlohmann::json::object();
    for (const auto& [key, value] : c.measured) measured[key] = value;
    nlohmann::json limits = nlohmann::json::object();  // {key: {min, max}}, an unbounded side left out
    for (const sim::Limit& l : c.limits) {
      nlohmann::json& j = limits[l.key] = nlohmann::json::object();
      if (std::isfinite(l.min)) j["min"] = l.min;
      if (std::isfinite(l.max)) j["max"] = l.max;
      if (j.empty()) limits.erase(l.key);
    }
    s.criterion.push_back({{"name", c.name},
                           {"kind", c.kind},
                           {"passed", c.passed},
                           {"measured", measured},
                           {"limits", limits},
                           {"message", c.message}});
  }
  if (r.video) {
    s.video = video.path.filename().string();
    s.video_codec = video.codec;
    s.video_note = video.note;
  }
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0)
    s.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
  log.write_summary(s);
  report::write_run_report(r.out);
  return s;
}

}  // namespace rekep::runner
