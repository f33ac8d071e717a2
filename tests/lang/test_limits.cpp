// Hostile sizes: long flat chains compile without recursion, and each documented limit (answer bytes, graph
// nodes, nesting, lists, input-dependent returns) holds at its value and refuses one past it with a located
// error, never a crash. The inputs are generated here.
#include <gtest/gtest.h>

#include <string>

#include "lang/compiler.hpp"
#include "lang/syntax.hpp"
#include "lang_test_util.hpp"

namespace rekep::lang::test {
namespace {

std::string repeat(const std::string& s, std::size_t n, const std::string& sep = "") {
  std::string r;
  r.reserve(n * (s.size() + sep.size()));
  for (std::size_t i = 0; i < n; ++i) r += (i ? sep : "") + s;
  return r;
}

// The program around one constraint body, as one_function writes it.
std::string program(const std::string& body) {
  return "num_stages = 1\ndef stage1_subgoal_constraint1(end_effector, keypoints):\n" + body +
         "\ngrasp_keypoints = [-1]\nrelease_keypoints = [-1]\n";
}

// The first diagnostic's message of compiling `text` for 1 keypoint ("" when it compiles).
std::string error_of(const std::string& text) {
  try {
    parse_answer(text, 1, "test");
  } catch (const LangError& e) {
    return e.diagnostics().at(0).message;
  }
  return "";
}

double value_at(const Program& p, double x) { return eval(p.at(0).subgoal.at(0), {0, 0, 0}, {x, 0, 0}); }

TEST(Limits, FlatSumOfTwentyThousandTermsCompiles) {
  // 360 KB, the answer of the crash report: a left-deep chain walked in loops by every pass
  const std::string text = program("    return " + repeat("keypoints[0][0]", 20000, " + "));
  const Program p = parse_answer(text, 1, "test");
  EXPECT_EQ(value_at(p, 0.5), 10000.0);
  EXPECT_EQ(p.at(0).subgoal.at(0).tape.num_nodes(), 19999u);
}

TEST(Limits, LongPostfixChainsCompile) {
  const Program p = one_function("    x = keypoints[0]\n    return np.sum(x" + repeat(".T", 100000) + ")", 1);
  EXPECT_EQ(value_at(p, 0.5), 0.5);
  const Program q = one_function("    return keypoints" + repeat("[0:1]", 50000) + "[0][0]", 1);
  EXPECT_EQ(value_at(q, 0.25), 0.25);
}

TEST(Limits, AnswerBytesAtAndPastTheLimit) {
  const std::string code = program("    return keypoints[0][0]");
  std::string at = code + "#";
  at += std::string(compiler::kMaxSourceBytes - at.size(), 'x');  // a comment to the limit
  ASSERT_EQ(at.size(), compiler::kMaxSourceBytes);
  EXPECT_EQ(error_of(at), "");
  EXPECT_EQ(error_of(at + "x"),
            "1048577 bytes: more than the limit of 1048576 bytes for an answer or a constraint file");
  // the 200,000-term answer (3.6 MB) of the crash report
  const std::string big = "```python\n" + program("    return " + repeat("keypoints[0][0]", 200000, " + ")) + "```\n";
  EXPECT_NE(error_of(big).find("more than the limit of 1048576 bytes"), std::string::npos);
}

TEST(Limits, GraphNodesAtAndPastTheLimit) {
  // x + x + ... with n terms for K = 1: 6 inputs, the constant 0 of the index, n - 1 additions
  const std::size_t n = compiler::kMaxNodes - 6;
  const auto sum = [](std::size_t terms) {
    return program("    x = keypoints[0][0]\n    return " + repeat("x", terms, "+"));
  };
  const Program p = parse_answer(sum(n), 1, "test");
  EXPECT_EQ(value_at(p, 1.0), static_cast<double>(n));
  try {
    parse_answer(sum(n + 1), 1, "test");
    ADD_FAILURE() << "compiled past the node limit";
  } catch (const LangError& e) {
    const Diagnostic& d = e.diagnostics().at(0);
    EXPECT_EQ(d.message, "the function is too large: more than 200000 nodes (inputs, constants and operations)");
    EXPECT_EQ(d.line, 4);
  }
}

TEST(Limits, ExpressionNestingAtAndPastTheLimit) {
  // each `not`, and the atom it ends in, is one level, inside the def's block (one level)
  const int n = syntax::kMaxExpressionNesting - 2;
  EXPECT_EQ(error_of(program("    return " + repeat("not ", n) + "1.0")), "");
  EXPECT_EQ(error_of(program("    return " + repeat("not ", n + 1) + "1.0")),
            "syntax error: expression nested too deeply (found '1.0')");
  // the other recursive forms, far past the limit: refused, not a stack overflow
  const std::size_t far = 20000;
  for (const std::string& e :
       {repeat("1.0", far, "**"), repeat("1.0 if keypoints[0][0] > 0 else ", far) + "2.0",
        repeat("abs(", far) + "1.0" + repeat(")", far), repeat("-", far) + "1.0",
        "keypoints[0][" + repeat("len(keypoints[", far) + "0" + repeat("])", far) + "]",
        "sum([1.0 " + repeat("for a in [1] ", far) + "])", repeat("(", far) + "1" + repeat(")", far)})
    EXPECT_NE(error_of(program("    return " + e)).find("nested too deeply"), std::string::npos) << e.substr(0, 60);
}

TEST(Limits, ElifChainCountsAsNestedBlocks) {
  const auto chain = [](int elifs) {
    return program("    x = keypoints[0][0]\n    if x > 0:\n        return 1.0\n" +
                   repeat("    elif x > 1:\n        return 2.0\n", static_cast<std::size_t>(elifs)) + "    return 0.0");
  };
  EXPECT_EQ(error_of(chain(syntax::kMaxBlockNesting - 2)), "");  // the def's body, the if's body: one level each
  EXPECT_EQ(error_of(chain(syntax::kMaxBlockNesting - 1)).rfind("syntax error: blocks nested too deeply", 0), 0u);
  EXPECT_EQ(error_of(chain(20000)).rfind("syntax error: blocks nested too deeply", 0), 0u);
}

TEST(Limits, ListsNestedOrLargePastTheLimit) {
  const std::string deep = "    a = [1.0]\n    for i in range(" + std::to_string(compiler::kMaxListDepth - 1) +
                           "):\n        a = [a]\n    return len(a) * keypoints[0][0]";
  EXPECT_EQ(error_of(program(deep)), "");
  const std::string deeper = "    a = [1.0]\n    for i in range(" + std::to_string(compiler::kMaxListDepth) +
                             "):\n        a = [a]\n    return len(a) * keypoints[0][0]";
  EXPECT_EQ(error_of(program(deeper)), "lists nested too deeply: more than 200 levels");
  EXPECT_EQ(error_of(program("    a = [1.0]\n    for i in range(40):\n        a = [a, a]\n    return keypoints[0][0]")),
            "a list of more than 65536 values, nested lists included");
  EXPECT_EQ(error_of(program("    a = []\n    for i in range(300):\n        a.append(a)\n    return keypoints[0][0]")),
            "a list of more than 65536 values, nested lists included");
}

TEST(Limits, InputDependentReturnsAtAndPastTheLimit) {
  const auto returns = [](int n) {
    return program("    x = keypoints[0][0]\n" +
                   repeat("    if x > 0:\n        return 1.0\n", static_cast<std::size_t>(n)) + "    return 0.0");
  };
  EXPECT_EQ(error_of(returns(compiler::kMaxSplits)), "");
  EXPECT_EQ(error_of(returns(compiler::kMaxSplits + 1)).rfind("more than 100 input-dependent `if`s that return", 0),
            0u);
}

}  // namespace
}  // namespace rekep::lang::test
