// `rekep propose`: keypoint proposal (A.5) on a task's VLM camera, as the VLM will see it.
//   rekep propose --task pen [--features builtin|dinov2:MODEL.onnx] [--out DIR] [--seed N] [--config YAML]
// Renders the task's VLM camera in simulation, proposes keypoints on the segmentation's object masks, and
// writes DIR/overlay.png (the numbered marks) and DIR/keypoints.json ({"init_keypoint_positions": K×3 world m,
// "pixels": K×[u, v], "groups": object id per keypoint, "objects": their names, ...}, which
// `rekep query --image DIR/overlay.png --keypoints DIR/keypoints.json` reads).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "commands.hpp"
#include "config/config.hpp"
#include "perception/features.hpp"
#include "perception/proposal.hpp"
#include "runner/data_path.hpp"
#include "runner/trial.hpp"

namespace fs = std::filesystem;

namespace rekep::app {
namespace {

struct ProposeOptions {
  std::string task = "pen", features, out = "propose", config_file;
  std::optional<std::uint64_t> seed;
};

void run_propose(const ProposeOptions& o) {
  const sim::Task task = sim::load_task(runner::resolve_task_dir(o.task));
  Config cfg = runner::task_config(task, o.config_file);
  if (!o.features.empty()) cfg.features = perception::parse_feature_spec(o.features, cfg.features);
  const runner::TaskProposal t = runner::propose_on_task(task, o.seed, cfg);
  const perception::Proposal& p = t.proposal;
  const perception::CameraFrame& frame = t.frame;
  const std::string& task_name = task.name;

  const fs::path out(o.out);
  fs::create_directories(out);
  cv::Mat bgr;
  cv::cvtColor(p.overlay, bgr, cv::COLOR_RGB2BGR);
  const fs::path png = out / "overlay.png";
  if (!cv::imwrite(png.string(), bgr)) throw std::runtime_error("cannot write '" + png.string() + "'");
  nlohmann::json j;
  j["task"] = task_name;
  j["camera"] = frame.camera;
  j["features"] = t.features;
  j["init_keypoint_positions"] = nlohmann::json::array();
  j["pixels"] = nlohmann::json::array();
  j["groups"] = nlohmann::json::array();
  j["objects"] = nlohmann::json::array();
  for (const perception::Keypoint& k : p.keypoints) {
    j["init_keypoint_positions"].push_back({k.position.x(), k.position.y(), k.position.z()});
    j["pixels"].push_back({k.pixel.x(), k.pixel.y()});
    j["groups"].push_back(k.group);
    const auto& objs = task.objects;
    j["objects"].push_back(k.group >= 0 && k.group < int(objs.size()) ? objs[std::size_t(k.group)].name : "");
  }
  const fs::path json = out / "keypoints.json";
  std::ofstream file(json);
  file << j.dump(2) << "\n";
  if (!file) throw std::runtime_error("cannot write '" + json.string() + "'");

  std::cout << "keypoints (" << p.keypoints.size() << " from " << p.candidates << " candidates on " << p.masks_used
            << " masks; features " << t.features << " " << t.features_ms << " ms, proposal " << t.proposal_ms
            << " ms):\n";
  for (std::size_t i = 0; i < p.keypoints.size(); ++i) {
    const perception::Keypoint& k = p.keypoints[i];
    std::cout << "  " << i << "  " << j["objects"][i].get<std::string>() << "  [" << k.position.x() << ", "
              << k.position.y() << ", " << k.position.z() << "]  pixel (" << k.pixel.x() << ", " << k.pixel.y()
              << ")\n";
  }
  std::cout << "wrote " << png.string() << " and " << json.string() << "\n";
}

}  // namespace

void add_propose_command(CLI::App& app) {
  auto o = std::make_shared<ProposeOptions>();
  CLI::App* cmd = app.add_subcommand("propose", "propose keypoints on a task's VLM camera; write the overlay and JSON");
  cmd->add_option("--task", o->task, "task name under tasks/ or a task folder (default pen)");
  cmd->add_option("--features", o->features, "feature backend: builtin (default) or dinov2:MODEL.onnx");
  cmd->add_option("--out", o->out, "folder for overlay.png and keypoints.json (default ./propose)");
  cmd->add_option("--seed", o->seed, "draw the task's object poses with this seed (default: the scene's poses)");
  cmd->add_option("--config", o->config_file, "YAML over the defaults (sections features, keypoint_proposer)");
  cmd->callback([o] { run_propose(*o); });
}

}  // namespace rekep::app
