// Python/NumPy semantics of the compiled tapes, checked against values worked out by hand, and the lexer,
// parser and checker on edge cases.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "lang_test_util.hpp"

namespace rekep::lang::test {
namespace {

// keypoints row i = (i, 10 i, 100 i) + offset; end_effector = (0.5, -1.5, 2)
double run(const std::string& body, int k = 4, const std::string& prelude = "", bool held_all = false) {
  const Program p = one_function(body, k, prelude);
  std::vector<double> ee{0.5, -1.5, 2.0}, kp;
  for (int i = 0; i < k; ++i) kp.insert(kp.end(), {1.0 * i + 0.25, 10.0 * i - 0.5, 100.0 * i + 0.125});
  return eval(p.at(0).subgoal.at(0), ee, kp, held_all);
}

TEST(Semantics, FloorModuloAndDivisionFollowPython) {
  EXPECT_EQ(run("    return (end_effector[1] * 5) % 2"), 0.5);    // -7.5 % 2 == 0.5
  EXPECT_EQ(run("    return (end_effector[1] * 5) // 2"), -4.0);  // -7.5 // 2 == -4
  EXPECT_EQ(run("    return end_effector[2] % -0.75"), -0.25);    // 2 % -0.75 == -0.25
  EXPECT_EQ(run("    return -7 // 2 + (-7 % 3) + 7 / 2"), -4 + 2 + 3.5);
  EXPECT_EQ(run("    return 2 ** 10 + 2 ** -1"), 1024.5);
  EXPECT_EQ(run("    return end_effector[2] ** 3"), 8.0);
}

TEST(Semantics, BuiltinMaxKeepsTheFirstExtremeAndIgnoresNaN) {
  EXPECT_EQ(run("    return max(0, end_effector[1])"), 0.0);
  EXPECT_EQ(run("    return max(0, end_effector[0])"), 0.5);
  EXPECT_EQ(run("    return min(end_effector)"), -1.5);
  EXPECT_EQ(run("    return max(0, np.arccos(end_effector[2]))"), 0.0);                  // max(0, nan) == 0
  EXPECT_TRUE(std::isnan(run("    return np.maximum(0, np.arccos(end_effector[2]))")));  // NumPy propagates
}

TEST(Semantics, NaNPropagatesWithoutThrowing) {
  EXPECT_TRUE(std::isnan(run("    return np.arccos(1.0000001 + 0 * end_effector[0])")));
  EXPECT_TRUE(std::isinf(run("    return end_effector[0] / 0.0")));
  // np.arccos(1.0000001) alone is NaN for every input: a compile error (Checks.ExpressionsNaNForEveryInput...)
}

TEST(Semantics, IndexingForms) {
  // row i = (i + .25, 10 i - .5, 100 i + .125)
  EXPECT_EQ(run("    return keypoints[2, 1]"), 19.5);
  EXPECT_EQ(run("    return keypoints[-1][0]"), 3.25);
  EXPECT_EQ(run("    return np.sum(keypoints[..., 2])"), 600.5);
  EXPECT_EQ(run("    return np.sum(keypoints[[1, 3]][:, 0])"), 1.25 + 3.25);
  EXPECT_EQ(run("    return np.sum(keypoints[2, :2])"), 2.25 + 19.5);
  EXPECT_EQ(run("    return np.sum(keypoints[[0, 3], [2, 1]])"), 0.125 + 29.5);
  EXPECT_EQ(run("    return keypoints[::-2, 0][0]"), 3.25);
  EXPECT_EQ(run("    return keypoints[:, np.newaxis, 1].shape[1] + len(keypoints[1:3])"), 1 + 2);
  EXPECT_EQ(run("    return keypoints.T[1, 3]"), 29.5);
  EXPECT_EQ(run("    return np.sum(keypoints[np.array([True, False, False, True]), 0])"), 0.25 + 3.25);
}

TEST(Semantics, ReductionsBroadcastingAndLinearAlgebra) {
  EXPECT_EQ(run("    return np.mean(keypoints, axis=0)[1]"), (-0.5 + 9.5 + 19.5 + 29.5) / 4);
  EXPECT_EQ(run("    return keypoints.max(axis=1)[2]"), 200.125);
  EXPECT_EQ(run("    return np.min(keypoints)"), -0.5);
  EXPECT_EQ(run("    return np.linalg.norm(np.array([3.0, 4.0]) + 0 * end_effector[:2])"), 5.0);
  EXPECT_EQ(run("    return np.linalg.norm(np.array([[3.0, 4.0], [6.0, 8.0]]), axis=1)[1]"), 10.0);
  EXPECT_EQ(run("    return np.linalg.norm(end_effector, ord=1)"), 4.0);
  EXPECT_EQ(run("    return np.cross(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))[2]"), 1.0);
  EXPECT_EQ(run("    return np.dot(end_effector, end_effector)"), 0.25 + 2.25 + 4.0);
  EXPECT_EQ(run("    return np.array([[1, 2], [3, 4]]) @ np.array([1, 1]) @ np.array([1, 10])", 4), 3 + 70);
  EXPECT_EQ(run("    return np.sum(keypoints[:2] - end_effector)"),
            (0.25 + 1.25) - 1.0 + (-0.5 + 9.5) + 3.0 + (0.125 + 100.125) - 4.0);
  EXPECT_EQ(run("    return np.clip(end_effector, -1, 1).sum()"), 0.5 - 1 + 1);
  EXPECT_DOUBLE_EQ(run("    return np.degrees(np.pi) + np.rad2deg(np.deg2rad(30))"), 210.0);
}

TEST(Semantics, ControlFlowIsUnrolled) {
  EXPECT_EQ(run("    t = 0\n    for i in range(3):\n        t += keypoints[i, 0]\n    return t"), 0.25 + 1.25 + 2.25);
  EXPECT_EQ(run("    return sum(p[0] for p in keypoints if True)"), 0.25 + 1.25 + 2.25 + 3.25);
  EXPECT_EQ(run("    a, b = keypoints[0, :2]\n    return a - b"), 0.75);
  EXPECT_EQ(run("    v = np.zeros(3)\n    v[1] = end_effector[2]\n    v[::2] = 7\n    return v.sum()"), 16.0);
  EXPECT_EQ(run("    out = []\n    for i, j in zip([0, 1], [2, 3]):\n        out.append(keypoints[j, 0] - keypoints[i, "
                "0])\n    return out[0] + out[-1]"),
            4.0);
  EXPECT_EQ(run("    for i in range(10):\n        if i == 2:\n            break\n    return i"), 2.0);
  EXPECT_EQ(run("    return helper(keypoints, 2)", 4, "def helper(kp, i, scale=2.0):\n    return kp[i, 0] * scale\n"),
            4.5);
}

TEST(Semantics, InputDependentIfBecomesASelectWithAWarning) {
  const std::string body =
      "    d = end_effector[0] - keypoints[0, 0]\n    if d > 0:\n        return d\n    return -2 * d";
  const Program p = one_function(body);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_TRUE(p.warnings[0].warning);
  EXPECT_EQ(p.warnings[0].line, 4);
  const Constraint& c = p.at(0).subgoal[0];
  std::vector<double> kp(12, 0.0);
  EXPECT_EQ(eval(c, {0.5, 0, 0}, kp), 0.5);
  EXPECT_EQ(eval(c, {-0.5, 0, 0}, kp), 1.0);
  Workspace ws(c.tape.workspace_size());
  std::vector<double> ee{-0.5, 0, 0}, dee(3), dkp(12);
  c.tape.gradient(ee.data(), kp.data(), {}, ws, dee.data(), dkp.data());
  EXPECT_EQ(dee[0], -2.0);
  EXPECT_EQ(dkp[0], 2.0);
}

TEST(Semantics, InputDependentIfAroundALoopWithBreak) {
  const std::string body =
      "    t = 0.0\n    if end_effector[0] > 0:\n        for i in range(4):\n            if i == 2:\n                "
      "break\n"
      "            t += keypoints[i, 0]\n    else:\n        t = 1.0\n    return t";
  EXPECT_EQ(run(body), 0.25 + 1.25);
}

TEST(Semantics, GraspHelperReadsTheGraspState) {
  const Program p = one_function("    return get_grasping_cost_by_keypoint_idx(2) + 0.5", 4);
  const Constraint& c = p.at(0).subgoal[0];
  EXPECT_TRUE(c.tape.is_constant_in_inputs());
  EXPECT_TRUE(c.tape.depends_on_grasp());
  Workspace ws(c.tape.workspace_size());
  std::vector<double> ee(3, 0), kp(12, 0);
  const std::vector<char> held{0, 0, 1, 0}, not_held{1, 1, 0, 1};
  EXPECT_EQ(c.tape.value(ee.data(), kp.data(), held, ws), 0.5);
  EXPECT_EQ(c.tape.value(ee.data(), kp.data(), not_held, ws), 1.5);
  EXPECT_EQ(c.tape.value(ee.data(), kp.data(), {}, ws), 1.5);  // past the end: not held
}

TEST(Semantics, EvaluationIsThreadSafeWithOneWorkspaceEach) {
  const Program p = parse_answer(read(data("corpus/good/pen.md")), 7, "pen.md");
  const Constraint& c = p.at(2).subgoal[0];
  std::vector<double> ee{0, 0, 0}, kp(21, 0.1);
  const double want = eval(c, ee, kp);
  std::vector<std::thread> ts;
  std::vector<int> ok(4, 0);
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([&, t] {
      Workspace ws(p.workspace_size());
      int good = 0;
      for (int i = 0; i < 10000; ++i) good += c.tape.value(ee.data(), kp.data(), {}, ws) == want;
      ok[static_cast<std::size_t>(t)] = good;
    });
  for (auto& t : ts) t.join();
  for (int g : ok) EXPECT_EQ(g, 10000);
  Workspace small(1);
  EXPECT_TRUE(std::isnan(c.tape.value(ee.data(), kp.data(), {}, small)));  // too small: NaN, no crash
}

TEST(Extraction, ProseAroundOneBlockAndBareCode) {
  const std::string md =
      "Here is my plan.\n\n```python\nnum_stages = 1\n"
      "def stage1_subgoal_constraint1(end_effector, keypoints):\n    return keypoints[1, 0]\n"
      "grasp_keypoints = [-1]\nrelease_keypoints = [-1]\n```\nDone.\n";
  const Program p = parse_answer(md);
  EXPECT_EQ(p.num_keypoints, 2);  // inferred: highest index used + 1
  EXPECT_EQ(p.at(0).subgoal[0].line, 5);
  try {
    parse_answer("```python\nnum_stages = 1\n  x = 1\n```\n");
    ADD_FAILURE();
  } catch (const LangError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].line, 3);  // line in the answer, not in the block
    EXPECT_NE(e.diagnostics()[0].message.find("unexpected indent"), std::string::npos);
  }
}

TEST(Lexer, ContinuationsCommentsTabsAndSemicolons) {
  EXPECT_EQ(
      run("    a = (1 +\n         2)  # comment\n    b = 3 \\\n        + 4; c = [1,\n 2,]\n    return a + b + len(c)"),
      12.0);
  EXPECT_EQ(run("\tx = 1.5e1\n\treturn x"), 15.0);
  EXPECT_EQ(run("    s = 'a' \"b\"\n    '''doc\n    string'''\n    return 1"), 1.0);
}

TEST(Checks, RejectionsNameTheFunctionLineAndColumn) {
  auto error_of = [](const std::string& body, int k = 4) {
    try {
      one_function(body, k);
    } catch (const LangError& e) {
      return e.diagnostics().at(0);
    }
    return Diagnostic{};
  };
  Diagnostic d = error_of("    return keypoints[4, 0]");
  EXPECT_EQ(d.function, "stage1_subgoal_constraint1");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 22);  // the offending index
  EXPECT_EQ(d.source_line, "    return keypoints[4, 0]");
  EXPECT_NE(d.message.find("keypoint index 4 is out of range"), std::string::npos);
  EXPECT_NE(error_of("    keypoints[0, 0] = 1\n    return 0").message.find("view of an input"), std::string::npos);
  EXPECT_NE(error_of("    v = keypoints[0]\n    v[0] = 1\n    return 0").message.find("view"), std::string::npos);
  EXPECT_NE(error_of("    a = np.zeros(3)\n    b = a\n    b[0] = 1\n    return a[0]").message.find("also bound"),
            std::string::npos);
  EXPECT_NE(error_of("    return keypoints + end_effector[:2]").message.find("could not be broadcast"),
            std::string::npos);
  EXPECT_NE(error_of("    return np.linalg.inv(keypoints)").message.find("linalg.inv"), std::string::npos);
  EXPECT_NE(error_of("    return keypoints.tolist()").message.find("'tolist'"), std::string::npos);
  EXPECT_NE(error_of("    for i in range(100000):\n        pass\n    return 0").message.find("exceeds the limit"),
            std::string::npos);
  EXPECT_NE(error_of("    if keypoints[0] > 0:\n        return 1\n    return 0").message.find("ambiguous"),
            std::string::npos);
  EXPECT_NE(error_of("    return 1 / 0").message.find("division by zero"), std::string::npos);
  EXPECT_NE(error_of("    print(keypoints)\n    return 0").message.find("'print' is not allowed"), std::string::npos);
  EXPECT_NE(error_of("    return [x for x in keypoints[:, 0] if x > 0][0]").message.find("unknown at compile time"),
            std::string::npos);
  EXPECT_NE(error_of("    return (lambda x: x)(1)").message.find("lambda"), std::string::npos);
  EXPECT_NE(error_of("    x = 1.5\n    return keypoints[x]").message.find("valid indices"), std::string::npos);
}

// The first diagnostic of compiling `body` for k keypoints (an empty one when it compiles).
Diagnostic first_error(const std::string& body, int k) {
  try {
    one_function(body, k);
  } catch (const LangError& e) {
    return e.diagnostics().at(0);
  }
  return Diagnostic{};
}

TEST(Checks, KeypointSlicesMustSelectExistingKeypoints) {
  // The example: with 3 keypoints, keypoints[3:7] is out of range (NumPy: empty, and its mean NaN).
  Diagnostic d = first_error("    return np.mean(keypoints[3:7], axis=0)[0]", 3);
  EXPECT_EQ(d.function, "stage1_subgoal_constraint1");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 30);  // the slice
  EXPECT_EQ(d.source_line, "    return np.mean(keypoints[3:7], axis=0)[0]");
  EXPECT_EQ(d.message, "slice keypoints[3:7] is out of range: 3 keypoints (indices 0..2)");
  // Empty slices within the bounds.
  EXPECT_EQ(first_error("    return np.sum(keypoints[3:])", 3).message,
            "slice keypoints[3:] selects no keypoints: 3 keypoints (indices 0..2)");
  EXPECT_EQ(first_error("    return np.sum(keypoints[1:1, 0])", 4).message,
            "slice keypoints[1:1] selects no keypoints: 4 keypoints (indices 0..3)");
  EXPECT_EQ(first_error("    return np.sum(keypoints[2:0])", 4).message,
            "slice keypoints[2:0] selects no keypoints: 4 keypoints (indices 0..3)");
  // Bounds past either end.
  EXPECT_EQ(first_error("    return np.sum(keypoints[-5:])", 4).message,
            "slice keypoints[-5:] is out of range: 4 keypoints (indices 0..3)");
  EXPECT_EQ(first_error("    return np.sum(keypoints[:5:2])", 4).message,
            "slice keypoints[:5:2] is out of range: 4 keypoints (indices 0..3)");
  // Slices that select existing keypoints compile as before (the stop may be K, negative bounds count from K).
  EXPECT_EQ(run("    return np.sum(keypoints[1:4, 0])"), 1.25 + 2.25 + 3.25);
  EXPECT_EQ(run("    return np.sum(keypoints[-4:-3, 0])"), 0.25);
  EXPECT_EQ(run("    return keypoints[::-1, 0][0]"), 3.25);
  // Other axes and other arrays keep NumPy's clipping: only the keypoint count is checked.
  EXPECT_EQ(run("    return len(end_effector[1:10]) + np.sum(end_effector[3:])"), 2.0);
  EXPECT_EQ(run("    return np.sum(keypoints[0, 1:10])"), -0.5 + 0.125);
}

TEST(Checks, KeypointIndexSetsMustSelectExistingKeypoints) {
  Diagnostic d = first_error("    return np.sum(keypoints[[0, 4]])", 4);
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 29);  // the index list
  EXPECT_EQ(d.message, "keypoint index 4 is out of range: 4 keypoints (indices 0..3)");
  EXPECT_EQ(first_error("    return np.sum(keypoints[np.array([False, False, False])])", 3).message,
            "this index selects no keypoints: 3 keypoints (indices 0..2)");
  EXPECT_EQ(first_error("    return keypoints[-4, 0]", 3).message,
            "keypoint index -4 is out of range: 3 keypoints (indices 0..2)");
}

TEST(Checks, ExpressionsNaNForEveryInputAreErrors) {
  Diagnostic d = first_error("    x = end_effector[0]\n    return x + np.mean(end_effector[3:])", 4);
  EXPECT_EQ(d.line, 4);
  EXPECT_EQ(d.column, 16);  // the call of np.mean
  EXPECT_EQ(d.message, "mean of an empty array (axis 0 of shape (0,)): NaN for every input");
  EXPECT_EQ(first_error("    return np.mean(np.zeros((0, 3)), axis=0)[1]", 4).message,
            "mean of an empty array (axis 0 of shape (0, 3)): NaN for every input");
  EXPECT_EQ(first_error("    return np.arccos(1.0000001)", 4).message,
            "this expression is NaN for every input (arccos of constants 1)");
  EXPECT_NE(first_error("    return end_effector[0] + (np.inf - np.inf)", 4).message.find("NaN for every input"),
            std::string::npos);
  EXPECT_NE(first_error("    return 0 * np.inf", 4).message.find("NaN for every input"), std::string::npos);
  // NaN for some inputs only is the program's business (the solvers charge it as nonfinite_penalty).
  EXPECT_TRUE(std::isnan(run("    return np.arccos(end_effector[2])")));
  // A mean with no output elements (over axis 0 of a (3, 0) array) is empty, not NaN.
  EXPECT_EQ(run("    return len(np.mean(np.zeros((3, 0)), axis=0))"), 0.0);
}

TEST(Checks, KeypointCountInferredWithoutKCoversTheSlices) {
  // No K given: it is inferred from the indices used (as `rekep check` without -k), so keypoints[3:7] means 7.
  const Program p = parse_answer(
      "num_stages = 1\ndef stage1_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(np.mean(keypoints[3:7], axis=0))\ngrasp_keypoints = [-1]\nrelease_keypoints = [-1]\n");
  EXPECT_EQ(p.num_keypoints, 7);
}

}  // namespace
}  // namespace rekep::lang::test
