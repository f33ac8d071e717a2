// The corpus: every good answer compiles and matches CPython + NumPy (fixtures.json, from make_fixtures.py) on
// random inputs, every gradient matches central finite differences, every bad answer fails with the expected
// diagnostic at the expected line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "lang_test_util.hpp"

namespace rekep::lang::test {
namespace {

namespace fs = std::filesystem;

double fixture_number(const nlohmann::json& v) {
  if (v.is_null()) return std::nan("");
  if (v.is_string()) return v.get<std::string>() == "inf" ? INFINITY : -INFINITY;
  return v.get<double>();
}

struct Case {
  std::string file;
  nlohmann::json fixture;
};

std::vector<Case> cases() {
  const nlohmann::json all = nlohmann::json::parse(read(data("fixtures.json")));
  std::vector<Case> r;
  for (auto it = all.begin(); it != all.end(); ++it) r.push_back({it.key(), it.value()});
  return r;
}

TEST(Corpus, HasEnoughAnswers) {
  int good = 0, bimanual = 0, bad = 0;
  for (const auto& e : fs::directory_iterator(data("corpus/good"))) {
    ++good;
    if (read(e.path().string()).find("left_stage1") != std::string::npos) ++bimanual;
  }
  for (const auto& e : fs::directory_iterator(data("corpus/bad"))) bad += e.path().extension() == ".py";
  EXPECT_GE(good, 20);
  EXPECT_GE(bimanual, 3);
  EXPECT_GE(bad, 10);
  EXPECT_EQ(cases().size(), static_cast<std::size_t>(good)) << "regenerate fixtures.json with make_fixtures.py";
}

TEST(Corpus, ValuesMatchNumPy) {
  std::size_t compared = 0, exact = 0;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.file);
    const std::string text = read(data("corpus/good/" + c.file));
    const int k = c.fixture["keypoints"].get<int>();
    const Program p = parse_answer(text, k, c.file);
    std::set<std::string> names;
    for (const Constraint* x : p.all()) names.insert(x->name);
    EXPECT_EQ(names.size(), c.fixture["values"]["none"].size()) << "the program defines other functions than Python";
    for (const char* mode : {"none", "all"}) {
      for (auto it = c.fixture["values"][mode].begin(); it != c.fixture["values"][mode].end(); ++it) {
        const Constraint* f = find(p, it.key());
        ASSERT_NE(f, nullptr) << it.key();
        for (std::size_t i = 0; i < c.fixture["inputs"].size(); ++i) {
          const auto& in = c.fixture["inputs"][i];
          std::vector<double> ee = in["end_effector"].get<std::vector<double>>(), kp;
          for (const auto& row : in["keypoints"])
            for (double x : row.get<std::vector<double>>()) kp.push_back(x);
          const double want = fixture_number(it.value()[i]);
          const double got = eval(*f, ee, kp, std::string(mode) == "all");
          ++compared;
          if (std::isnan(want)) {
            EXPECT_TRUE(std::isnan(got)) << it.key() << " input " << i << ": got " << got << ", NumPy gives nan";
            ++exact;
            continue;
          }
          if (got == want) ++exact;
          EXPECT_NEAR(got, want, 1e-12 * std::max(1.0, std::fabs(want)))
              << it.key() << " input " << i << " grasped " << mode;
        }
      }
    }
  }
  EXPECT_GT(compared, 500u);
  // most values are bit-identical (elementwise ops and sequential reductions are what NumPy does)
  EXPECT_GT(static_cast<double>(exact), 0.9 * static_cast<double>(compared))
      << exact << " of " << compared << " bit-exact";
  std::cout << "[ corpus ] " << exact << " of " << compared << " values bit-identical to NumPy\n";
}

TEST(Corpus, GradientsMatchFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::size_t checked = 0;
  for (const auto& e : fs::directory_iterator(data("corpus/good"))) {
    const std::string text = read(e.path().string());
    const int k = *stated_keypoints(text);
    const Program p = parse_answer(text, k, e.path().filename().string());
    Workspace ws(p.workspace_size());
    const std::vector<char> held(static_cast<std::size_t>(k), 0);
    for (const Constraint* c : p.all()) {
      for (int trial = 0; trial < 5; ++trial) {
        std::vector<double> x(static_cast<std::size_t>(3 + 3 * k));
        for (double& v : x) v = u(rng);
        std::vector<double> g(x.size());
        const double val = c->tape.gradient(x.data(), x.data() + 3, held, ws, g.data(), g.data() + 3);
        ASSERT_EQ(val, c->tape.value(x.data(), x.data() + 3, held, ws));
        if (!std::isfinite(val)) continue;
        for (std::size_t i = 0; i < x.size(); ++i) {
          const double h = 1e-6, x0 = x[i];
          x[i] = x0 + h;
          const double fp = c->tape.value(x.data(), x.data() + 3, held, ws);
          x[i] = x0 - h;
          const double fm = c->tape.value(x.data(), x.data() + 3, held, ws);
          x[i] = x0;
          // skip kinks (abs, max, select) and domain edges: the one-sided slopes disagree there
          const double fr = (fp - val) / h, fl = (val - fm) / h;
          if (!std::isfinite(fp) || !std::isfinite(fm) || std::fabs(fr - fl) > 1e-3 * std::max(1.0, std::fabs(fr)))
            continue;
          const double fd = (fp - fm) / (2 * h);
          EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::fabs(fd)))
              << e.path().filename() << " " << c->name << " d/dx[" << i << "]";
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 5000u);
}

TEST(Corpus, BadAnswersReportTheExpectedDiagnostic) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(data("corpus/bad"))) {
    if (e.path().extension() != ".py") continue;
    ++n;
    const std::string text = read(e.path().string());
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex("# expect: ([0-9]+): ([^\n]*)"))) << e.path();
    const int line = std::stoi(m[1]);
    const std::string want = m[2];
    SCOPED_TRACE(e.path().filename().string());
    try {
      parse_answer(text, stated_keypoints(text), e.path().filename().string());
      ADD_FAILURE() << "accepted a bad program";
    } catch (const LangError& err) {
      bool hit = false;
      for (const Diagnostic& d : err.diagnostics()) hit |= d.line == line && d.message.find(want) != std::string::npos;
      EXPECT_TRUE(hit) << "expected line " << line << ": " << want << "\ngot:\n" << err.what();
      EXPECT_NE(std::string(err.what()).find(e.path().filename().string() + ":" + std::to_string(line) + ":"),
                std::string::npos);
    }
  }
  EXPECT_GE(n, 10);
}

TEST(Corpus, PenProgramHasTheReferenceStructure) {
  const Program p = parse_answer(read(data("corpus/good/pen.md")), 7, "pen.md");
  EXPECT_EQ(p.num_stages, 3);
  EXPECT_EQ(p.num_arms, 1);
  EXPECT_EQ(p.at(0).grasp_keypoint, 1);
  EXPECT_EQ(p.at(2).release_keypoint, 1);
  EXPECT_EQ(p.at(2).subgoal.size(), 2u);
  ASSERT_EQ(p.at(1).path.size(), 1u);
  EXPECT_TRUE(p.at(1).path[0].tape.is_constant_in_inputs());
  EXPECT_TRUE(p.at(1).path[0].tape.depends_on_grasp());
  EXPECT_TRUE(p.at(0).subgoal[0].tape.depends_on_end_effector());
  EXPECT_FALSE(p.at(1).subgoal[0].tape.depends_on_end_effector());
  EXPECT_EQ(p.at(0).subgoal[0].docstring, "The gripper is at the pen's grasp point, keypoint 1.");
  EXPECT_NE(p.at(0).subgoal[0].source.find("return np.linalg.norm(end_effector - keypoints[1])"), std::string::npos);
  EXPECT_EQ(p.at(0).subgoal[0].line, 9);  // line of the def in pen.md
}

TEST(Folder, ReferenceLayoutLoadsLikeTheAnswer) {
  const Program f = load_folder(data("folders/pen"));
  const Program a = parse_answer(read(data("corpus/good/pen.md")), 7, "pen.md");
  EXPECT_EQ(f.num_keypoints, 7);  // from metadata.json
  ASSERT_EQ(f.num_stages, a.num_stages);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> ee(3), kp(21);
  for (double& v : ee) v = u(rng);
  for (double& v : kp) v = u(rng);
  for (int s = 0; s < 3; ++s) {
    EXPECT_EQ(f.at(s).grasp_keypoint, a.at(s).grasp_keypoint);
    EXPECT_EQ(f.at(s).release_keypoint, a.at(s).release_keypoint);
    ASSERT_EQ(f.at(s).subgoal.size(), a.at(s).subgoal.size());
    ASSERT_EQ(f.at(s).path.size(), a.at(s).path.size());
    for (std::size_t i = 0; i < f.at(s).subgoal.size(); ++i)
      EXPECT_EQ(eval(f.at(s).subgoal[i], ee, kp), eval(a.at(s).subgoal[i], ee, kp));
  }
}

TEST(Folder, BimanualLayout) {
  const Program f = load_folder(data("folders/bimanual"));
  EXPECT_EQ(f.num_arms, 2);
  EXPECT_EQ(f.num_stages, 2);
  EXPECT_EQ(f.at(0, 0).grasp_keypoint, 0);
  EXPECT_EQ(f.at(0, 1).grasp_keypoint, 1);
  EXPECT_EQ(f.at(1, 1).release_keypoint, 1);
  ASSERT_EQ(f.at(1, 1).subgoal.size(), 1u);
  EXPECT_EQ(f.at(1, 1).subgoal[0].name, "right_stage2_subgoal_constraint1");
}

TEST(Folder, BrokenMetadataIsNamed) {
  const fs::path dir = fs::temp_directory_path() / "rekep_lang_badfolder";
  fs::create_directories(dir);
  {
    std::ofstream(dir / "metadata.json")
        << "{\"num_stages\": 2, \"grasp_keypoints\": [1], \"release_keypoints\": [-1, -1]}";
  }
  try {
    load_folder(dir.string());
    ADD_FAILURE();
  } catch (const LangError& e) {
    EXPECT_NE(std::string(e.what()).find("metadata.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("\"grasp_keypoints\" has 1 entries but num_stages = 2"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rekep::lang::test
