#include "vlm/cache.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <unordered_map>

namespace rekep::vlm {
namespace {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (true) {
    const std::size_t nl = text.find('\n', pos);
    std::string line = text.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return lines;
}

std::string strip(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The right-hand side of the first top-level line `name = ...` (comment removed; a bracketed value may continue
// on the following lines until its brackets balance); `line` gets its 1-based number; empty if absent.
std::string find_assignment(const std::vector<std::string>& lines, const std::string& name, int& line) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l.rfind(name, 0) != 0) continue;
    const std::string rest = strip(l.substr(name.size()));
    if (rest.empty() || rest[0] != '=' || (rest.size() > 1 && rest[1] == '=')) continue;
    line = static_cast<int>(i) + 1;
    std::string value;
    int depth = 0;
    for (std::size_t j = i; j < lines.size(); ++j) {
      std::string part = j == i ? rest.substr(1) : lines[j];
      part = part.substr(0, part.find('#'));
      for (char c : part) depth += (c == '[') - (c == ']');
      value += part + " ";
      if (depth <= 0) break;
    }
    return strip(value);
  }
  return "";
}

void check_keypoint_list(const nlohmann::json& v, const std::string& name, int line, int num_stages) {
  const std::string where = name + " (line " + std::to_string(line) + ")";
  if (!v.is_array()) throw std::runtime_error(where + " is not a list");
  if (static_cast<int>(v.size()) != num_stages)
    throw std::runtime_error(where + " has " + std::to_string(v.size()) +
                             " entries but num_stages = " + std::to_string(num_stages) + "; write one entry a stage");
  for (std::size_t s = 0; s < v.size(); ++s) {
    const nlohmann::json& e = v[s];
    const bool pair = e.is_array() && e.size() == 2 && e[0].is_number_integer() && e[1].is_number_integer();
    if (!e.is_number_integer() && !pair)
      throw std::runtime_error(where + ": entry " + std::to_string(s) + " (" + e.dump() +
                               ") is neither a keypoint index nor a [left, right] pair");
  }
}

}  // namespace

std::vector<std::uint8_t> encode_png(const cv::Mat& rgb) {
  if (rgb.empty() || rgb.type() != CV_8UC3)
    throw std::invalid_argument("encode_png: expected a non-empty CV_8UC3 RGB image, got type " +
                                std::to_string(rgb.type()) + " of " + std::to_string(rgb.cols) + "x" +
                                std::to_string(rgb.rows));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);  // OpenCV writes BGR buffers
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) throw std::runtime_error("encode_png: OpenCV could not encode the image");
  return png;
}

AnswerMetadata parse_answer_metadata(const std::string& answer) {
  const std::vector<std::string> lines = split_lines(answer);
  AnswerMetadata m;
  int line = 0;
  const std::string n = find_assignment(lines, "num_stages", line);
  if (n.empty()) throw std::runtime_error("num_stages = N not found in the answer");
  std::size_t used = 0;
  try {
    m.num_stages = std::stoi(n, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != n.size() || m.num_stages < 1)
    throw std::runtime_error("num_stages (line " + std::to_string(line) + ") is '" + n +
                             "', expected a positive integer");
  for (const char* name : {"grasp_keypoints", "release_keypoints"}) {
    const std::string v = find_assignment(lines, name, line);
    if (v.empty()) throw std::runtime_error(std::string(name) + " = [...] not found in the answer");
    const nlohmann::json j = nlohmann::json::parse(v, nullptr, false);
    if (j.is_discarded())
      throw std::runtime_error(std::string(name) + " (line " + std::to_string(line) + ") is '" + v +
                               "', expected a list of integers");
    check_keypoint_list(j, name, line, m.num_stages);
    (std::string(name) == "grasp_keypoints" ? m.grasp_keypoints : m.release_keypoints) = j;
  }
  return m;
}

std::map<std::string, std::string> constraint_groups(const std::string& answer) {
  const std::vector<std::string> lines = split_lines(answer);
  std::vector<std::pair<std::string, std::vector<std::string>>> functions;  // in order of first definition
  std::unordered_map<std::string, std::size_t> index;
  std::size_t start = 0;
  std::string name;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l.rfind("def ", 0) == 0) {
      start = i;
      name = l.substr(4, l.find('(') == std::string::npos ? std::string::npos : l.find('(') - 4);
    }
    if (l.rfind("    return ", 0) == 0 && !name.empty()) {
      std::vector<std::string> body(lines.begin() + static_cast<std::ptrdiff_t>(start),
                                    lines.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      auto it = index.find(name);
      if (it == index.end()) {
        index.emplace(name, functions.size());
        functions.emplace_back(name, std::move(body));
      } else {
        functions[it->second].second = std::move(body);
      }
    }
  }
  std::map<std::string, std::string> groups;
  for (const auto& [fname, body] : functions) {
    const std::size_t last = fname.rfind('_');
    const std::string key = last == std::string::npos ? "" : fname.substr(0, last);
    std::string& text = groups[key];
    for (std::size_t i = 0; i < body.size(); ++i) text += body[i] + (i + 1 < body.size() ? "\n" : "");
    text += "\n\n";
  }
  return groups;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + path.string() + "'");
}

void write_program_files(const std::filesystem::path& folder, const std::string& answer,
                         const Eigen::MatrixX3d& keypoints) {
  const AnswerMetadata m = parse_answer_metadata(answer);
  nlohmann::ordered_json meta;  // the reference's key order
  nlohmann::ordered_json kp = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < keypoints.rows(); ++i) kp.push_back({keypoints(i, 0), keypoints(i, 1), keypoints(i, 2)});
  meta["init_keypoint_positions"] = kp;
  meta["num_keypoints"] = keypoints.rows();
  meta["num_stages"] = m.num_stages;
  meta["grasp_keypoints"] = m.grasp_keypoints;
  meta["release_keypoints"] = m.release_keypoints;
  write_text(folder / "metadata.json", meta.dump());
  for (const auto& [group, text] : constraint_groups(answer)) {
    if (group.empty()) continue;  // a function without "_" in its name belongs to no stage
    write_text(folder / (group + "_constraints.txt"), text);
  }
}

std::string cache_folder_name(const std::string& instruction) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d_%H-%M-%S", &local);
  std::string name = instruction;
  for (char& c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == ' ')
      c = '_';
    else if (u < 0x20 || c == '/' || c == '\\' || c == ':' || c == '*' || c == '?' || c == '"' || c == '<' ||
             c == '>' || c == '|')
      c = '_';
    else
      c = static_cast<char>(std::tolower(u));
  }
  return std::string(stamp) + "_" + name;
}

}  // namespace rekep::vlm
