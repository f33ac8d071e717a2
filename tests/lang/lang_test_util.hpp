// Shared helpers of the lang tests: reading corpus files and evaluating a constraint on plain vectors.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "lang/program.hpp"

namespace rekep::lang::test {

inline std::string data(const std::string& rel) { return std::string(REKEP_TEST_DATA) + "/lang/" + rel; }

inline std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// "keypoints: N" anywhere in the text (corpus files state the K they were written for)
inline std::optional<int> stated_keypoints(const std::string& text) {
  std::smatch m;
  if (std::regex_search(text, m, std::regex("keypoints:\\s*([0-9]+)"))) return std::stoi(m[1]);
  return std::nullopt;
}

inline const Constraint* find(const Program& p, const std::string& name) {
  for (const Constraint* c : p.all())
    if (c->name == name) return c;
  return nullptr;
}

inline double eval(const Constraint& c, const std::vector<double>& ee, const std::vector<double>& kp,
                   bool held_all = false) {
  std::vector<char> held(kp.size() / 3, held_all ? 1 : 0);
  Workspace ws(c.tape.workspace_size());
  return c.tape.value(ee.data(), kp.data(), held, ws);
}

// A one-function program around `body` (indented code of stage1_subgoal_constraint1), compiled for k keypoints.
inline Program one_function(const std::string& body, int k = 4, const std::string& prelude = "") {
  const std::string text = prelude + "num_stages = 1\ndef stage1_subgoal_constraint1(end_effector, keypoints):\n" +
                           body + "\ngrasp_keypoints = [-1]\nrelease_keypoints = [-1]\n";
  return parse_answer(text, k, "test");
}

}  // namespace rekep::lang::test
