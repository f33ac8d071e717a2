#include "runner/keypoints.hpp"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace rekep::runner {

std::optional<math::Points3> folder_keypoints(const std::string& program) {
  const fs::path meta = fs::path(program) / "metadata.json";
  if (!fs::is_directory(program) || !fs::exists(meta)) return std::nullopt;
  std::ifstream in(meta);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument(meta.string() + ": not JSON");
  if (!j.contains("init_keypoint_positions")) return std::nullopt;
  const auto& rows = j["init_keypoint_positions"];
  if (!rows.is_array()) throw std::invalid_argument(meta.string() + ": init_keypoint_positions is not a list of rows");
  math::Points3 p(rows.size(), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].is_array() || rows[i].size() != 3)
      throw std::invalid_argument(meta.string() + ": init_keypoint_positions[" + std::to_string(i) +
                                  "] is not 3 numbers (x, y, z in m)");
    for (int k = 0; k < 3; ++k) {
      if (!rows[i][k].is_number())
        throw std::invalid_argument(meta.string() + ": init_keypoint_positions[" + std::to_string(i) + "][" +
                                    std::to_string(k) + "] is not a number");
      p(i, k) = rows[i][k].get<double>();
    }
  }
  return p;
}

const char* KeypointChoice::name(Source s) {
  switch (s) {
    case task: return "task";
    case folder: return "folder";
    case folder_snapped: return "folder_snapped";
  }
  return "?";
}

KeypointChoice choose_keypoints(sim::MujocoEnv& env, const std::optional<math::Points3>& folder, double tolerance) {
  KeypointChoice c;
  if (!folder) {
    c.positions = env.annotated_keypoints();
    return c;
  }
  // Registering measures each point's nearest object surface; the run registers its choice afterwards.
  const math::Points3 snapped = env.register_keypoints(*folder);
  double worst = 0;
  for (Eigen::Index i = 0; i < folder->rows(); ++i) {
    c.folder_distance.push_back((snapped.row(i) - folder->row(i)).norm());
    worst = std::max(worst, c.folder_distance.back());
  }
  if (worst <= tolerance) {
    c.source = KeypointChoice::folder;
    c.positions = snapped;
    return c;
  }
  std::ostringstream far;
  far << std::fixed << std::setprecision(1);
  for (std::size_t i = 0; i < c.folder_distance.size(); ++i)
    if (c.folder_distance[i] > tolerance) far << (far.tellp() > 0 ? ", " : "") << i << ": " << 100 * c.folder_distance[i] << " cm";
  std::ostringstream m;
  m << "the program folder's keypoints (metadata.json init_keypoint_positions) are not of this scene: "
    << "keypoint(s) farther than " << 100 * tolerance << " cm from its surfaces (" << far.str() << "); ";
  const math::Points3 annotated = env.annotated_keypoints();
  if (annotated.rows() == folder->rows()) {
    c.source = KeypointChoice::task;
    c.positions = annotated;
    m << "using the task's " << annotated.rows() << " annotated keypoints instead";
  } else {
    c.source = KeypointChoice::folder_snapped;
    c.positions = snapped;
    m << "the task annotates " << annotated.rows() << " keypoints, the folder " << folder->rows()
      << ": the folder's are snapped onto this scene's nearest surfaces (moved by the distances above)";
  }
  c.notice = m.str();
  return c;
}

}  // namespace rekep::runner
