// `rekep query`: ask the VLM for a task's constraint program and write it as a cache folder (reference layout).
//   rekep query --task pen [--instruction TEXT] [--out DIR] [--seed N]
//       renders the task's VLM camera, proposes keypoints (perception), draws the numbered overlay, queries,
//       validates with repair, writes the folder, prints the program.
//   rekep query --image OVERLAY.png --keypoints KP.json --instruction TEXT [--arms 2] [--out DIR]
//       the same from a given image: KP.json is a K×3 array of world points (m), or an object with
//       "init_keypoint_positions" (K×3, e.g. a metadata.json) and optionally "pixels" (K×2 [u, v]): with pixels
//       the numbered marks are drawn on the image; without, the image must already carry them.
// The server: constraint_generator.base_url / OPENAI_BASE_URL, the key: OPENAI_API_KEY.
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
#include "perception/proposal.hpp"
#include "runner/data_path.hpp"
#include "runner/trial.hpp"
#include "vlm/cache.hpp"
#include "vlm/generator.hpp"

namespace fs = std::filesystem;

namespace rekep::app {
namespace {

struct QueryOptions {
  std::string task, image, keypoints, instruction, out, config_file;
  int arms = 1;
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

// KP.json: K×3 world points, or {"init_keypoint_positions": K×3, "pixels": K×2 (optional)}.
std::vector<perception::Keypoint> read_keypoints(const std::string& path, bool* has_pixels) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--keypoints: cannot read '" + path + "'");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw std::runtime_error(path + ": not valid JSON");
  const nlohmann::json& rows = j.is_object() ? j.value("init_keypoint_positions", nlohmann::json()) : j;
  if (!rows.is_array() || rows.empty())
    throw std::runtime_error(path +
                             ": expected a non-empty K×3 array of world points (m), or an object with "
                             "\"init_keypoint_positions\"");
  const nlohmann::json pixels = j.is_object() ? j.value("pixels", nlohmann::json()) : nlohmann::json();
  *has_pixels = !pixels.is_null();
  if (*has_pixels && (!pixels.is_array() || pixels.size() != rows.size()))
    throw std::runtime_error(path + ": \"pixels\" must hold one [u, v] per keypoint (" + std::to_string(rows.size()) +
                             ")");
  std::vector<perception::Keypoint> kps(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string where = path + ": keypoint " + std::to_string(i);
    if (!rows[i].is_array() || rows[i].size() != 3) throw std::runtime_error(where + ": expected [x, y, z]");
    for (int d = 0; d < 3; ++d) {
      if (!rows[i][d].is_number())
        throw std::runtime_error(where + ": coordinate " + std::to_string(d) + " is not a number");
      kps[i].position[d] = rows[i][d].get<double>();
    }
    if (*has_pixels) {
      const nlohmann::json& p = pixels[i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_number_integer() || !p[1].is_number_integer())
        throw std::runtime_error(where + ": pixel must be [u, v] (integers)");
      kps[i].pixel = Eigen::Vector2i(p[0].get<int>(), p[1].get<int>());
    }
  }
  return kps;
}

// The overlay and keypoints from the task's VLM camera: render, propose (A.5), draw.
vlm::Query query_from_image(const QueryOptions& o) {
  if (o.keypoints.empty()) throw std::invalid_argument("--image needs --keypoints KP.json");
  if (o.instruction.empty()) throw std::invalid_argument("--image needs --instruction TEXT");
  const cv::Mat bgr = cv::imread(o.image, cv::IMREAD_COLOR);
  if (bgr.empty()) throw std::runtime_error("--image: cannot read '" + o.image + "' as an image");
  vlm::Query q;
  cv::cvtColor(bgr, q.overlay, cv::COLOR_BGR2RGB);
  bool has_pixels = false;
  const std::vector<perception::Keypoint> kps = read_keypoints(o.keypoints, &has_pixels);
  if (has_pixels) q.overlay = perception::draw_keypoint_overlay(q.overlay, kps);
  q.keypoints.resize(static_cast<Eigen::Index>(kps.size()), 3);
  for (std::size_t i = 0; i < kps.size(); ++i) q.keypoints.row(static_cast<Eigen::Index>(i)) = kps[i].position;
  q.instruction = o.instruction;
  q.num_arms = o.arms;
  return q;
}

void run_query(const QueryOptions& o) {
  if (o.task.empty() == o.image.empty()) throw std::invalid_argument("give either --task NAME or --image PNG");
  const std::optional<sim::Task> task =
      o.task.empty() ? std::nullopt : std::optional<sim::Task>(sim::load_task(runner::resolve_task_dir(o.task)));
  const Config cfg = task ? runner::task_config(*task, o.config_file) : config::load_file_if_given(o.config_file);
  vlm::client_options(cfg.constraint_generator);  // fails early (no key) before rendering anything
  const vlm::Query q = task ? runner::task_query(*task, o.seed, cfg, o.instruction) : query_from_image(o);
  const fs::path out = o.out.empty() ? fs::path("vlm_query") / vlm::cache_folder_name(q.instruction) : fs::path(o.out);
  const std::string answer = runner::generate_program(q, cfg, out, o.quiet);
  std::cout << answer << (answer.empty() || answer.back() == '\n' ? "" : "\n");
  std::cerr << "rekep: valid program written to " << out.string() << "; run it with: rekep run --program "
            << out.string() << "\n";
}

}  // namespace

void add_query_command(CLI::App& app) {
  auto o = std::make_shared<QueryOptions>();
  CLI::App* cmd = app.add_subcommand("query", "ask the VLM for a task's constraint program (writes a cache folder)");
  cmd->add_option("--task", o->task, "task name under tasks/ or a task folder: render, propose keypoints, query");
  cmd->add_option("--image", o->image, "an overlay PNG instead of a task (with --keypoints and --instruction)");
  cmd->add_option("--keypoints", o->keypoints, "JSON: K×3 world points, or {init_keypoint_positions, pixels}");
  cmd->add_option("--instruction", o->instruction, "the task instruction (default: the task's)");
  cmd->add_option("--arms", o->arms, "arm count with --image (1 or 2)")->check(CLI::Range(1, 2));
  cmd->add_option("--seed", o->seed, "draw the task's object poses with this seed (default: the scene's poses)");
  cmd->add_option("--out", o->out, "folder to write (default: vlm_query/<time>_<instruction>)");
  cmd->add_option("--config", o->config_file, "YAML over the defaults (section constraint_generator)");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o] { run_query(*o); });
}

}  // namespace rekep::app
