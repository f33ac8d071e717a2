#include "runner/folder_keypoints.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace fs = std::filesystem;

namespace rekep::runner {

std::optional<math::Points3> folder_keypoints(const std::string& program) {
  const fs::path meta = fs::path(program) / "metadata.json";
  if (!fs::is_directory(program) || !fs::exists(meta)) return std::nullopt;
  std::ifstream in(meta, std::ios::binary);
  return parse_init_keypoints(std::string(std::istreambuf_iterator<char>(in), {}), meta.string());
}

std::optional<math::Points3> parse_init_keypoints(const std::string& json_text, const std::string& source) {
  const nlohmann::json j = nlohmann::json::parse(json_text, nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument(source + ": not JSON");
  if (!j.is_object() || !j.contains("init_keypoint_positions")) return std::nullopt;
  const auto& rows = j["init_keypoint_positions"];
  if (!rows.is_array()) throw std::invalid_argument(source + ": init_keypoint_positions is not a list of rows");
  math::Points3 p(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].is_array() || rows[i].size() != 3)
      throw std::invalid_argument(source + ": init_keypoint_positions[" + std::to_string(i) +
                                  "] is not 3 numbers (x, y, z in m)");
    for (std::size_t k = 0; k < 3; ++k) {
      if (!rows[i][k].is_number())
        throw std::invalid_argument(source + ": init_keypoint_positions[" + std::to_string(i) + "][" +
                                    std::to_string(k) + "] is not a number");
      p(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = rows[i][k].get<double>();
    }
  }
  return p;
}

}  // namespace rekep::runner
