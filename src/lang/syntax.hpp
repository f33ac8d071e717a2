// Internal: the Python subset's syntax tree, and the indentation-aware lexer + recursive-descent parser.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rekep::lang::syntax {

// Nesting the parser accepts: brackets, unary operators, exponents, conditional expressions, calls and
// subscripts, comprehension clauses (expressions); indented blocks and elif chains (blocks).
inline constexpr int kMaxExpressionNesting = 200;
inline constexpr int kMaxBlockNesting = 50;

// A located error inside one source text (line/column 1-based).
struct SyntaxError {
  int line, column;
  std::string message;
};

enum class Ex : std::uint8_t {
  Name,
  Int,
  Float,
  Str,
  True,
  False,
  None,
  Ellipsis,
  Tuple,
  List,
  ListComp,   // kids: elements; comp: kids[0] = element, comps = generators
  Attr,       // kids[0].name
  Call,       // kids[0] = callee, kids[1..] = positional args, kw = keyword args
  Subscript,  // kids[0] = value, kids[1] = index (Tuple for a, b)
  Slice,      // kids: lower, upper, step (Ex::None placeholder when absent; flags in ival)
  Unary,      // op: Neg, Pos, Not, Invert; kids[0] = operand
  Bin,        // op: a binary Operator; kids: left, right
  Compare,    // kids: operands; cmp: one per comparison
  BoolOp,     // op: And or Or; kids: operands
  IfExp,      // kids: body, test, orelse
  Lambda,
  Dict,
  Star,  // parsed only to be rejected with a clear message
};

// The operator of an Ex::Unary, Ex::Bin, Ex::BoolOp or St::AugAssign.
enum class Operator : std::uint8_t {
  None,
  // binary
  Add,
  Sub,
  Mul,
  Div,
  FloorDiv,
  Mod,
  Pow,
  MatMul,
  BitAnd,
  BitOr,
  BitXor,
  LShift,
  RShift,
  // unary
  Neg,
  Pos,
  Not,
  Invert,
  // boolean
  And,
  Or,
};
// One comparison of an Ex::Compare.
enum class Comparison : std::uint8_t { Lt, Le, Gt, Ge, Eq, Ne, In, NotIn, Is, IsNot };

const char* text(Operator o);    // as written: "+", "//", "not", "and", ...
const char* text(Comparison c);  // "<", "not in", "is not", ...

struct Comprehension;
struct Keyword;

struct Expr {
  Ex kind = Ex::None;
  int line = 0, column = 0;
  Operator op = Operator::None;
  std::int64_t ival = 0;
  double fval = 0;
  std::string name;  // Name id, Attr attribute, Str value
  std::vector<Expr> kids;
  std::vector<Comparison> cmp;  // Compare: one per pair of operands
  std::vector<Keyword> kw;      // Call: keyword arguments
  std::vector<Comprehension> comps;

  Expr();
  Expr(Expr&&) noexcept;
  Expr& operator=(Expr&&) noexcept;
  Expr(const Expr&) = delete;  // a copy would recurse down a long chain
  Expr& operator=(const Expr&) = delete;
  ~Expr();  // frees the children in a loop: a chain of 100 000 operators does not recurse
};

struct Comprehension {
  Expr target, iter;
  std::vector<Expr> ifs;
};

struct Keyword {
  std::string name;
  Expr value;
};

enum class St : std::uint8_t { Expr, Assign, AugAssign, Return, If, For, Def, Import, Pass, Break, Continue, Other };

struct Stmt {
  St kind = St::Pass;
  int line = 0, column = 0, end_line = 0;
  Operator op = Operator::None;     // AugAssign operator (binary)
  std::vector<Expr> targets;        // Assign: a = b = value (each target); AugAssign/For: one
  Expr value;                       // Assign/AugAssign/Return/Expr value, If test, For iterable
  bool has_value = false;           // Return with a value
  std::vector<Stmt> body, orelse;   // If/For/Def
  std::string name;                 // Def name; Import: module; Other: keyword (while, class, ...)
  std::string alias;                // Import: `as` alias
  std::vector<std::string> params;  // Def parameters
  int num_defaults = 0;             // Def: parameters with defaults (rejected for constraints)
  std::vector<Expr> defaults;
};

struct Module {
  std::vector<Stmt> body;
  std::vector<std::string> lines;                     // source lines, for diagnostics and def source text
  std::vector<std::pair<int, std::string>> comments;  // (line, text after '#') of whole-line comments
};

// Parse a source text; throws SyntaxError at the first error.
Module parse(std::string_view text);

}  // namespace rekep::lang::syntax
