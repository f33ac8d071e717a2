// Internal to the compiler: the expression graph of one compilation (inputs, constants, operations) and the
// symbolic values the interpreter computes with (constants or static-shape arrays of graph nodes).
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "lang/compiler.hpp"
#include "lang/ops.hpp"
#include "lang/syntax.hpp"

namespace rekep::lang::compiler::detail {

// Graph node kinds besides the tape operations (ops::Op).
constexpr std::uint8_t kInput = 254, kConst = 255;

struct Loc {
  int line = 0, column = 0;
};

[[noreturn]] inline void fail(const Loc& at, std::string msg) {
  throw CompileError{at.line, at.column, std::move(msg)};
}

std::string number_text(double x);
// "3 keypoints (indices 0..2)": what a keypoint index or slice is checked against.
std::string keypoint_range(int k);

struct BNode {
  std::uint8_t op;
  int a, b, c;
  double val;
};

// The expression graph of one compilation: inputs, constants (deduplicated) and operations (hash-consed).
class Graph {
 public:
  Graph(int k, const Loc* loc);
  int num_keypoints() const { return k_; }
  // Where the graph's own errors (a node too many, NaN for every input) are located: the interpreter's place.
  const Loc* location() const { return loc_; }
  void set_location(const Loc* loc) { loc_ = loc; }
  // The node of constant v (one per bit pattern).
  int constant(double v);
  bool is_const(int id) const { return nodes[static_cast<std::size_t>(id)].op == kConst; }
  double val(int id) const { return nodes[static_cast<std::size_t>(id)].val; }
  // The node of o(a, b, c): folded when the operands are constants, simplified by exact identities, shared.
  int op(ops::Op o, int a, int b = -1, int c = -1);
  std::vector<BNode> nodes;

 private:
  int k_;
  const Loc* loc_;
  std::unordered_map<std::uint64_t, int> consts_, cse_;
  int push(BNode n);
};

enum class DT : std::uint8_t { Bool, Int, Float };
enum class VK : std::uint8_t { None, Arr, List, Tuple, Fn, Builtin, Method, Module, Str, Ellipsis };

struct Value {
  VK k = VK::None;
  DT dt = DT::Float;
  bool py = false;    // a Python scalar (int/float/bool), not a NumPy array or scalar
  bool view = false;  // a view of another array (slice, .T, a parameter): item assignment would alias
  std::vector<int> shape;
  std::vector<int> el;  // node ids, row-major
  std::vector<Value> items;
  std::string name;
  const syntax::Stmt* def = nullptr;  // Fn: its def
  int depth = 0;                      // List/Tuple: levels of lists, itself included (Interp::measure)
  std::size_t weight = 0;             // List/Tuple: values inside it, nested ones included
  std::size_t size() const { return el.size(); }
  bool scalar() const { return k == VK::Arr && shape.empty(); }
};

std::size_t numel(const std::vector<int>& s);
std::string shape_str(const std::vector<int>& s);  // "(2, 3)", "(3,)"
const char* kind_name(const Value& v);             // Python's name of the value's type
inline DT promote(DT a, DT b) { return std::max(a, b); }

}  // namespace rekep::lang::compiler::detail
