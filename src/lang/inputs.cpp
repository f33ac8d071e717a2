#include "lang/inputs.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rekep::lang {

std::vector<ConstraintInput> parse_inputs(const std::string& json_text, const std::string& source, int* k) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(source + ": invalid JSON: " + e.what());
  }
  if (!j.is_array())
    throw std::invalid_argument(source + ": expected a JSON array of {\"end_effector\", \"keypoints\"} objects");
  std::vector<ConstraintInput> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& o = j[i];
    const std::string where = source + ": input " + std::to_string(i);
    if (!o.is_object() || !o.contains("end_effector") || !o.contains("keypoints"))
      throw std::invalid_argument(where + ": expected an object with \"end_effector\" and \"keypoints\"");
    auto number = [&](const nlohmann::json& v, const std::string& what) {
      if (!v.is_number()) throw std::invalid_argument(where + ": " + what + " must be a number");
      return v.get<double>();
    };
    ConstraintInput x;
    const auto& ee = o["end_effector"];
    if (!ee.is_array() || ee.size() != 3) throw std::invalid_argument(where + ": end_effector must be [x, y, z]");
    for (std::size_t c = 0; c < 3; ++c)
      x.end_effector.push_back(number(ee[c], "end_effector[" + std::to_string(c) + "]"));
    const auto& kp = o["keypoints"];
    if (!kp.is_array() || kp.empty())
      throw std::invalid_argument(where + ": keypoints must be a non-empty array of [x, y, z]");
    if (*k == 0) *k = static_cast<int>(kp.size());
    if (static_cast<int>(kp.size()) != *k)
      throw std::invalid_argument(where + ": keypoints has " + std::to_string(kp.size()) + " rows, expected " +
                                  std::to_string(*k));
    for (std::size_t r = 0; r < kp.size(); ++r) {
      if (!kp[r].is_array() || kp[r].size() != 3)
        throw std::invalid_argument(where + ": keypoints[" + std::to_string(r) + "] must be [x, y, z]");
      for (std::size_t c = 0; c < 3; ++c)
        x.keypoints.push_back(number(kp[r][c], "keypoints[" + std::to_string(r) + "][" + std::to_string(c) + "]"));
    }
    out.push_back(std::move(x));
  }
  return out;
}

}  // namespace rekep::lang
