// The expression graph (constant folding with the tape's own functions, exact identities, sharing) and values.
#include "lang/compiler_graph.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

namespace rekep::lang::compiler::detail {

std::string number_text(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

std::string keypoint_range(int k) {
  return std::to_string(k) + " keypoints (indices 0.." + std::to_string(k - 1) + ")";
}

Graph::Graph(int k, const Loc* loc) : k_(k), loc_(loc) {
  for (int i = 0; i < 3 + 3 * k; ++i) nodes.push_back({kInput, i, -1, -1, 0});
}

int Graph::constant(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  auto it = consts_.find(bits);
  if (it != consts_.end()) return it->second;
  const int id = push({kConst, -1, -1, -1, v});
  consts_.emplace(bits, id);
  return id;
}

int Graph::op(ops::Op o, int a, int b, int c) {
  const bool ca = is_const(a), cb = b < 0 || is_const(b), cc = c < 0 || is_const(c);
  if (o != ops::Grasp && ca && cb && cc) {
    const double x = val(a), y = b < 0 ? 0 : val(b), z = c < 0 ? 0 : val(c);
    const double r = ops::apply(o, x, y, z);
    // an operation on constants that makes a NaN out of numbers: NaN whatever the inputs
    if (std::isnan(r) && !std::isnan(x) && !std::isnan(y) && !std::isnan(z))
      fail(*loc_, std::string("this expression is NaN for every input (") + ops::name(o) + " of constants " +
                      number_text(x) + (b < 0 ? "" : ", " + number_text(y)) + ")");
    return constant(r);
  }
  // exact identities only (results equal to NumPy's up to the sign of a zero)
  if ((o == ops::Mul && cb && val(b) == 1.0) || (o == ops::Div && cb && val(b) == 1.0) ||
      ((o == ops::Add || o == ops::Sub) && cb && val(b) == 0.0))
    return a;
  if ((o == ops::Mul && ca && val(a) == 1.0) || (o == ops::Add && ca && val(a) == 0.0)) return b;
  if (o == ops::Select) {
    if (is_const(c)) return val(c) != 0 ? a : b;
    if (a == b) return a;
  }
  const std::uint64_t key = (static_cast<std::uint64_t>(o) << 56) | (static_cast<std::uint64_t>(a + 1) << 37) |
                            (static_cast<std::uint64_t>(b + 1) << 18) | static_cast<std::uint64_t>(c + 1);
  auto it = cse_.find(key);
  if (it != cse_.end()) return it->second;
  const int id = push({o, a, b, c, 0});
  cse_.emplace(key, id);
  return id;
}

int Graph::push(BNode n) {
  if (nodes.size() >= kMaxNodes)
    fail(*loc_, "the function is too large: more than " + std::to_string(kMaxNodes) +
                    " nodes (inputs, constants and operations)");
  nodes.push_back(n);
  return static_cast<int>(nodes.size() - 1);
}

std::size_t numel(const std::vector<int>& s) {
  std::size_t n = 1;
  for (int d : s) n *= static_cast<std::size_t>(d);
  return n;
}

std::string shape_str(const std::vector<int>& s) {
  std::string r = "(";
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  if (s.size() == 1) r += ",";
  return r + ")";
}

const char* kind_name(const Value& v) {
  switch (v.k) {
    case VK::None: return "None";
    case VK::Arr: return v.py ? (v.dt == DT::Float ? "float" : v.dt == DT::Int ? "int" : "bool") : "array";
    case VK::List: return "list";
    case VK::Tuple: return "tuple";
    case VK::Fn: return "function";
    case VK::Builtin: return "built-in function";
    case VK::Method: return "method";
    case VK::Module: return "module";
    case VK::Str: return "str";
    case VK::Ellipsis: return "ellipsis";
  }
  return "?";
}

}  // namespace rekep::lang::compiler::detail
