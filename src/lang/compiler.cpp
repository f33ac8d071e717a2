// Static checks and the symbolic-execution compiler: Python subset -> flat scalar tape (see compiler.hpp).
// NumPy's semantics are reproduced on static shapes: broadcasting, basic/advanced indexing, reductions,
// dtypes (bool/int/float64) for constants, Python scalars vs NumPy scalars. Nothing like it exists as a
// Debian library (the alternatives embed CPython), so it is written here.
#include "lang/compiler.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

#include "lang/ops.hpp"

namespace rekep::lang {

using syntax::Ex;
using syntax::Expr;
using syntax::St;
using syntax::Stmt;

namespace compiler {
namespace {

constexpr std::uint8_t kInput = 254, kConst = 255;

struct Loc {
  int line = 0, column = 0;
};

[[noreturn]] void fail(const Loc& at, std::string msg) { throw CompileError{at.line, at.column, std::move(msg)}; }

std::string number_text(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

// "3 keypoints (indices 0..2)": what a keypoint index or slice is checked against.
std::string keypoint_range(int k) {
  return std::to_string(k) + " keypoints (indices 0.." + std::to_string(k - 1) + ")";
}

struct BNode {
  std::uint8_t op;
  int a, b, c;
  double val;
};

// The expression graph of one compilation: inputs, constants (deduplicated) and operations (hash-consed).
class Graph {
 public:
  Graph(int k, const Loc* loc) : k_(k), loc_(loc) {
    for (int i = 0; i < 3 + 3 * k; ++i) nodes.push_back({kInput, i, -1, -1, 0});
  }
  int num_keypoints() const { return k_; }
  int constant(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    auto it = consts_.find(bits);
    if (it != consts_.end()) return it->second;
    const int id = push({kConst, -1, -1, -1, v});
    consts_.emplace(bits, id);
    return id;
  }
  bool is_const(int id) const { return nodes[static_cast<std::size_t>(id)].op == kConst; }
  double val(int id) const { return nodes[static_cast<std::size_t>(id)].val; }
  int op(ops::Op o, int a, int b = -1, int c = -1) {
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
  std::vector<BNode> nodes;

 private:
  int k_;
  const Loc* loc_;
  std::unordered_map<std::uint64_t, int> consts_, cse_;
  int push(BNode n) {
    if (nodes.size() >= kMaxNodes)
      fail(*loc_, "the function is too large: more than " + std::to_string(kMaxNodes) + " operations");
    nodes.push_back(n);
    return static_cast<int>(nodes.size() - 1);
  }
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
  const Stmt* def = nullptr;
  std::size_t size() const { return el.size(); }
  bool scalar() const { return k == VK::Arr && shape.empty(); }
};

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

DT promote(DT a, DT b) { return std::max(a, b); }

const std::set<std::string>& np_functions() {
  static const std::set<std::string> s{
      "array", "asarray", "zeros", "ones", "dot", "cross", "mean", "sum", "max", "min", "amax", "amin", "abs",
      "absolute", "sqrt", "square", "maximum", "minimum", "clip", "arccos", "arcsin", "arctan", "arctan2", "sin",
      "cos", "tan", "exp", "log", "degrees", "radians", "deg2rad", "rad2deg", "float64", "sign", "linalg",
      "pi", "e", "inf", "newaxis", "stack", "vstack", "hstack", "concatenate", "matmul"};
  return s;
}
const std::set<std::string>& value_attributes() {
  static const std::set<std::string> s{"T", "mean", "max", "min", "sum", "copy", "dot", "append", "shape",
                                       "ndim", "size", "flatten"};
  return s;
}
const std::set<std::string>& builtins() {
  static const std::set<std::string> s{"abs", "min", "max", "sum", "len", "float", "int", "range", "zip",
                                       "enumerate", "list", "tuple", "pow", "bool",
                                       "get_grasping_cost_by_keypoint_idx"};
  return s;
}
const std::set<std::string>& forbidden_calls() {
  static const std::set<std::string> s{"exec", "eval", "open", "getattr", "setattr", "delattr", "compile",
                                       "globals", "locals", "vars", "input", "breakpoint", "exit", "quit",
                                       "help", "dir", "print", "memoryview", "type", "object", "super",
                                       "classmethod", "staticmethod", "property", "id", "hash"};
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// Static checks
// ---------------------------------------------------------------------------------------------------------

class Checker {
 public:
  Checker(const syntax::Module& m, const std::string& file) : m_(m), file_(file) {}
  std::vector<Diagnostic> run() {
    for (const Stmt& s : m_.body)
      if (s.kind == St::Def) defs_.insert(s.name);
    for (const Stmt& s : m_.body) stmt(s, "");
    recursion();
    return std::move(out_);
  }

 private:
  const syntax::Module& m_;
  const std::string& file_;
  std::vector<Diagnostic> out_;
  std::set<std::string> defs_, np_alias_{"np"};
  std::map<std::string, std::vector<std::pair<std::string, Loc>>> calls_;  // caller -> (callee, where)

  void report(const std::string& fn, int line, int col, std::string msg) {
    Diagnostic d;
    d.file = file_;
    d.function = fn;
    d.line = line;
    d.column = col;
    d.message = std::move(msg);
    if (line >= 1 && static_cast<std::size_t>(line) <= m_.lines.size()) d.source_line = m_.lines[static_cast<std::size_t>(line - 1)];
    out_.push_back(std::move(d));
  }
  void name_check(const std::string& fn, const std::string& n, int line, int col) {
    if (n.find("__") != std::string::npos) report(fn, line, col, "dunder names are not allowed: '" + n + "'");
  }

  void stmt(const Stmt& s, const std::string& fn) {
    switch (s.kind) {
      case St::Import:
        if (s.name != "numpy")
          report(fn, s.line, s.column, "import of '" + s.name + "' is not allowed: only `import numpy as np`");
        else
          np_alias_.insert(s.alias.empty() ? "numpy" : s.alias);
        break;
      case St::Other: {
        static const std::map<std::string, std::string> why{
            {"while", "while loops are not allowed (unbounded); use `for i in range(N)`"},
            {"from", "from-imports are not allowed: only `import numpy as np`"},
            {"for-else", "for-else is not supported"},
        };
        auto it = why.find(s.name);
        report(fn, s.line, s.column,
               it != why.end() ? it->second : "'" + s.name + "' statements are not supported in constraint code");
        break;
      }
      case St::Def:
        name_check(fn, s.name, s.line, s.column);
        if (!fn.empty() && defs_.count(s.name)) report(fn, s.line, s.column, "nested function shadows '" + s.name + "'");
        for (const std::string& p : s.params) name_check(s.name, p, s.line, s.column);
        for (const Expr& d : s.defaults) expr(d, fn);
        for (const Stmt& b : s.body) stmt(b, fn.empty() ? s.name : fn);
        return;
      default:
        break;
    }
    for (const Expr& t : s.targets) expr(t, fn);
    if (s.kind != St::Import && s.kind != St::Other) expr(s.value, fn);
    for (const Stmt& b : s.body) stmt(b, fn);
    for (const Stmt& b : s.orelse) stmt(b, fn);
  }

  void expr(const Expr& e, const std::string& fn) {
    switch (e.kind) {
      case Ex::Name:
        name_check(fn, e.name, e.line, e.column);
        if (forbidden_calls().count(e.name))
          report(fn, e.line, e.column, "'" + e.name + "' is not allowed (no I/O, reflection or dynamic code)");
        break;
      case Ex::Attr: {
        name_check(fn, e.name, e.line, e.column);
        const Expr& base = e.kids[0];
        if (e.name.find("__") != std::string::npos) {
          // reported above
        } else if (base.kind == Ex::Name && np_alias_.count(base.name)) {
          if (!np_functions().count(e.name))
            report(fn, e.line, e.column, "'" + base.name + "." + e.name + "' is not in the supported NumPy subset");
        } else if (base.kind == Ex::Attr && base.name == "linalg") {
          if (e.name != "norm") report(fn, e.line, e.column, "'linalg." + e.name + "' is not supported (only linalg.norm)");
        } else if (!value_attributes().count(e.name)) {
          report(fn, e.line, e.column, "attribute '" + e.name + "' is not supported");
        }
        break;
      }
      case Ex::Call:
        if (e.kids[0].kind == Ex::Name && !fn.empty()) calls_[fn].emplace_back(e.kids[0].name, Loc{e.line, e.column});
        break;
      case Ex::Lambda: report(fn, e.line, e.column, "lambda is not supported; define a helper function"); return;
      case Ex::Dict: report(fn, e.line, e.column, "dict and set literals are not supported"); return;
      case Ex::Star: report(fn, e.line, e.column, "starred expressions are not supported"); break;
      case Ex::Bin:
        if (e.op == 'l' || e.op == 'r' || e.op == '^')
          report(fn, e.line, e.column, "bitwise shift/xor operators are not supported");
        break;
      default:
        break;
    }
    for (const Expr& k : e.kids) expr(k, fn);
    for (const auto& [k, v] : e.kw) {
      name_check(fn, k, v.line, v.column);
      expr(v, fn);
    }
    for (const auto& c : e.comps) {
      expr(c.target, fn);
      expr(c.iter, fn);
      for (const Expr& i : c.ifs) expr(i, fn);
    }
  }

  void recursion() {
    // depth-first search for a cycle among module functions; report the call that closes it
    std::map<std::string, int> state;  // 0 new, 1 on stack, 2 done
    std::function<void(const std::string&)> dfs = [&](const std::string& f) {
      state[f] = 1;
      for (const auto& [callee, at] : calls_[f]) {
        if (!defs_.count(callee)) continue;
        if (state[callee] == 1)
          report(f, at.line, at.column, "recursive call to '" + callee + "' is not allowed");
        else if (state[callee] == 0)
          dfs(callee);
      }
      state[f] = 2;
    };
    for (const std::string& f : defs_)
      if (state[f] == 0) dfs(f);
  }
};

}  // namespace

std::vector<Diagnostic> static_check(const syntax::Module& m, const std::string& file) { return Checker(m, file).run(); }

// ---------------------------------------------------------------------------------------------------------
// The symbolic interpreter
// ---------------------------------------------------------------------------------------------------------

namespace {

using Env = std::map<std::string, Value>;
using Kwargs = std::vector<std::pair<std::string, Value>>;
enum class Flow { Normal, Return, Break, Continue };

struct Frame {
  Env env;
  Value ret;
  bool in_loop = false;
  std::set<std::string> aliased;  // names bound to the same array as another name
};

// A return anywhere, or a break/continue that leaves `body` (not one inside a nested loop).
bool contains_jump(const std::vector<Stmt>& body, bool in_nested_loop = false) {
  for (const Stmt& s : body) {
    if (s.kind == St::Return) return true;
    if ((s.kind == St::Break || s.kind == St::Continue) && !in_nested_loop) return true;
    if (s.kind == St::If && (contains_jump(s.body, in_nested_loop) || contains_jump(s.orelse, in_nested_loop))) return true;
    if (s.kind == St::For && contains_jump(s.body, true)) return true;
  }
  return false;
}

struct IndexItem {
  enum K { Int, Slice, Ellipsis, NewAxis, Array } k;
  std::int64_t i = 0;
  std::optional<std::int64_t> start, stop, step;
  std::vector<int> shape;          // Array
  std::vector<std::int64_t> vals;  // Array
  Loc at;
};

class Interp {
 public:
  Interp(Graph& g, const Env& globals, const Graph* globals_graph, std::vector<CompileError>* warnings)
      : g_(g), globals_(globals), globals_graph_(globals_graph), warnings_(warnings) {}

  Loc loc;  // location of what is being compiled (for errors raised deep inside)

  // ----- values ------------------------------------------------------------------------------------------
  Value cscalar(double v, DT dt, bool py) {
    Value r;
    r.k = VK::Arr;
    r.dt = dt;
    r.py = py;
    r.el.push_back(g_.constant(v));
    return r;
  }
  Value arr(std::vector<int> shape, std::vector<int> el, DT dt, bool py = false) {
    Value r;
    r.k = VK::Arr;
    r.dt = dt;
    r.py = py && shape.empty();
    r.shape = std::move(shape);
    r.el = std::move(el);
    return r;
  }
  void check_size(std::size_t n) {
    if (n > kMaxElements)
      fail(loc, "array of " + std::to_string(n) + " elements exceeds the limit of " + std::to_string(kMaxElements));
  }
  bool all_const(const Value& v) const {
    for (int e : v.el)
      if (!g_.is_const(e)) return false;
    return true;
  }
  std::int64_t const_int(const Value& v, const char* what) {
    if (v.k != VK::Arr || !v.scalar() || v.dt == DT::Float)
      fail(loc, std::string(what) + " must be an integer, got " + (v.k == VK::Arr && v.scalar() ? "a float" : kind_name(v)));
    if (!g_.is_const(v.el[0])) fail(loc, std::string(what) + " must be a constant, not a value computed from the inputs");
    return static_cast<std::int64_t>(g_.val(v.el[0]));
  }

  // np.array semantics: nested lists/tuples of scalars and arrays -> one array
  Value to_array(const Value& v) {
    if (v.k == VK::Arr) return v;
    if (v.k != VK::List && v.k != VK::Tuple) fail(loc, std::string("expected an array, got ") + kind_name(v));
    std::vector<Value> parts;
    for (const Value& it : v.items) parts.push_back(to_array(it));
    if (parts.empty()) return arr({0}, {}, DT::Float);
    DT dt = DT::Bool;
    for (const Value& p : parts) {
      if (p.shape != parts[0].shape)
        fail(loc, "setting an array element with a sequence: inhomogeneous shapes " + shape_str(parts[0].shape) +
                      " and " + shape_str(p.shape));
      dt = promote(dt, p.dt);
    }
    std::vector<int> shape{static_cast<int>(parts.size())};
    shape.insert(shape.end(), parts[0].shape.begin(), parts[0].shape.end());
    std::vector<int> el;
    for (const Value& p : parts) el.insert(el.end(), p.el.begin(), p.el.end());
    check_size(el.size());
    return arr(std::move(shape), std::move(el), dt);
  }
  Value as_float(Value v) {
    v.dt = DT::Float;
    return v;
  }

  // ----- elementwise with broadcasting -------------------------------------------------------------------
  std::vector<int> broadcast_shape(const std::vector<int>& a, const std::vector<int>& b) {
    const std::size_t n = std::max(a.size(), b.size());
    std::vector<int> r(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int da = i < n - a.size() ? 1 : a[i - (n - a.size())];
      const int db = i < n - b.size() ? 1 : b[i - (n - b.size())];
      if (da != db && da != 1 && db != 1)
        fail(loc, "operands could not be broadcast together with shapes " + shape_str(a) + " " + shape_str(b));
      r[i] = da == 1 ? db : da;
    }
    return r;
  }
  // flat index into an array of shape `s` for each element of the broadcast shape `out`
  static std::vector<std::size_t> broadcast_index(const std::vector<int>& s, const std::vector<int>& out) {
    const std::size_t n = numel(out), off = out.size() - s.size();
    std::vector<std::size_t> strides(out.size(), 0);
    std::size_t st = 1;
    for (std::size_t i = s.size(); i-- > 0;) {
      strides[i + off] = s[i] == 1 ? 0 : st;
      st *= static_cast<std::size_t>(s[i]);
    }
    std::vector<std::size_t> idx(n);
    std::vector<int> m(out.size(), 0);
    for (std::size_t f = 0; f < n; ++f) {
      std::size_t p = 0;
      for (std::size_t d = 0; d < out.size(); ++d) p += strides[d] * static_cast<std::size_t>(m[d]);
      idx[f] = p;
      for (std::size_t d = out.size(); d-- > 0;) {
        if (++m[d] < out[d]) break;
        m[d] = 0;
      }
    }
    return idx;
  }
  template <class F>
  Value map2(const Value& a, const Value& b, DT dt, F f) {
    const std::vector<int> shape = broadcast_shape(a.shape, b.shape);
    check_size(numel(shape));
    const auto ia = broadcast_index(a.shape, shape), ib = broadcast_index(b.shape, shape);
    std::vector<int> el(ia.size());
    for (std::size_t i = 0; i < el.size(); ++i) el[i] = f(a.el[ia[i]], b.el[ib[i]]);
    return arr(shape, std::move(el), dt, a.py && b.py);
  }
  Value map1(const Value& a, ops::Op o, DT dt = DT::Float) {
    Value r = arr(a.shape, {}, dt, false);
    for (int e : a.el) r.el.push_back(g_.op(o, e));
    return r;
  }
  Value numeric(const Value& v) {
    if (v.k == VK::List || v.k == VK::Tuple) return to_array(v);
    if (v.k != VK::Arr) fail(loc, std::string("expected a number or an array, got ") + kind_name(v));
    return v;
  }

  // exact integer arithmetic on constants (Python int semantics), within int64
  std::int64_t int_op(char op, std::int64_t a, std::int64_t b) {
    std::int64_t r = 0;
    auto overflow = [&] { fail(loc, "integer overflow in constant arithmetic"); };
    switch (op) {
      case '+': if (__builtin_add_overflow(a, b, &r)) overflow(); return r;
      case '-': if (__builtin_sub_overflow(a, b, &r)) overflow(); return r;
      case '*': if (__builtin_mul_overflow(a, b, &r)) overflow(); return r;
      case 'f':
      case '%': {
        if (b == 0) fail(loc, "integer division or modulo by zero");
        if (a == INT64_MIN && b == -1) overflow();
        std::int64_t q = a / b, m = a % b;
        if (m != 0 && ((m < 0) != (b < 0))) {
          --q;
          m += b;
        }
        return op == 'f' ? q : m;
      }
      case 'p': {
        if (b < 0) fail(loc, "negative integer exponent");
        r = 1;
        for (std::int64_t i = 0; i < b; ++i) {
          if (__builtin_mul_overflow(r, a, &r)) fail(loc, "exponent too large: the integer power overflows");
          if (r == 0 || r == 1) break;
          if (r == -1 && a == -1) {
            r = (b % 2 == 0) ? 1 : -1;
            break;
          }
        }
        return r;
      }
      default: fail(loc, "unsupported integer operator");
    }
  }

  Value binop(char op, Value a, Value b) {
    if (op == '+' && a.k == b.k && (a.k == VK::List || a.k == VK::Tuple)) {
      a.items.insert(a.items.end(), b.items.begin(), b.items.end());
      check_size(a.items.size());
      return a;
    }
    if (op == '*' && (a.k == VK::List || a.k == VK::Tuple) && b.k == VK::Arr && b.py) {
      const std::int64_t n = const_int(b, "a list repetition count");
      Value r = a;
      r.items.clear();
      if (n > 0 && static_cast<std::size_t>(n) * a.items.size() > kMaxElements) check_size(kMaxElements + 1);
      for (std::int64_t i = 0; i < n; ++i) r.items.insert(r.items.end(), a.items.begin(), a.items.end());
      return r;
    }
    if (a.k == VK::Str || b.k == VK::Str) fail(loc, "string arithmetic is not supported");
    if ((a.k == VK::List || a.k == VK::Tuple) && (b.k == VK::List || b.k == VK::Tuple))
      fail(loc, std::string("unsupported operand types for this operator: ") + kind_name(a) + " and " + kind_name(b));
    a = numeric(a);
    b = numeric(b);
    a.view = b.view = false;
    if (op == '@') return matmul(a, b, false);
    const DT dt = promote(promote(a.dt, b.dt), DT::Int);
    if (op == '&' || op == '|') {
      if (a.dt != DT::Bool || b.dt != DT::Bool) fail(loc, "& and | are supported on booleans only");
      return map2(a, b, DT::Bool, [&](int x, int y) { return g_.op(op == '&' ? ops::And : ops::Or, x, y); });
    }
    if (dt == DT::Int && op != '/' && all_const(a) && all_const(b)) {
      if (op == 'p' && b.py && a.py && g_.val(b.el[0]) < 0) {
        return map2(as_float(a), as_float(b), DT::Float, [&](int x, int y) { return g_.op(ops::Pow, x, y); });
      }
      return map2(a, b, DT::Int, [&](int x, int y) {
        return g_.constant(static_cast<double>(int_op(op, static_cast<std::int64_t>(g_.val(x)), static_cast<std::int64_t>(g_.val(y)))));
      });
    }
    ops::Op o;
    switch (op) {
      case '+': o = ops::Add; break;
      case '-': o = ops::Sub; break;
      case '*': o = ops::Mul; break;
      case '/': o = ops::Div; break;
      case 'f': o = ops::FloorDiv; break;
      case '%': o = ops::Mod; break;
      case 'p': o = ops::Pow; break;
      default: fail(loc, std::string("unsupported operator '") + op + "'");
    }
    if ((op == '/' || op == 'f' || op == '%') && a.py && b.py && g_.is_const(b.el[0]) && g_.val(b.el[0]) == 0)
      fail(loc, "division by zero");
    if (op == 'p')
      for (int e : b.el)
        if (g_.is_const(e) && std::fabs(g_.val(e)) > 1e6) fail(loc, "absurd exponent " + std::to_string(g_.val(e)));
    const DT out = (op == '/' || dt == DT::Float) ? DT::Float : dt;
    return map2(a, b, out, [&](int x, int y) { return g_.op(o, x, y); });
  }

  Value compare(const std::string& c, Value a, Value b) {
    if (c == "is" || c == "is not") {
      const bool same = (a.k == VK::None && b.k == VK::None);
      if (a.k != VK::None && b.k != VK::None) fail(loc, "'is' is supported only to compare with None");
      return cscalar((c == "is") == same ? 1 : 0, DT::Bool, true);
    }
    if (c == "in" || c == "not in") fail(loc, "'in' comparisons are not supported");
    a = numeric(a);
    b = numeric(b);
    const ops::Op o = c == "<" ? ops::Lt : c == "<=" ? ops::Le : c == ">" ? ops::Gt : c == ">=" ? ops::Ge : c == "==" ? ops::Eq : ops::Ne;
    return map2(a, b, DT::Bool, [&](int x, int y) { return g_.op(o, x, y); });
  }

  // truth value: a constant, or a node (0/1 or any number; non-zero = true)
  int truth(const Value& v) {
    switch (v.k) {
      case VK::None: return g_.constant(0);
      case VK::List:
      case VK::Tuple: return g_.constant(v.items.empty() ? 0 : 1);
      case VK::Arr:
        if (v.size() != 1)
          fail(loc, "the truth value of an array with " + std::to_string(v.size()) +
                        " elements is ambiguous (use np.all/np.any-free formulations)");
        return g_.is_const(v.el[0]) ? g_.constant(g_.val(v.el[0]) != 0 ? 1 : 0) : g_.op(ops::Ne, v.el[0], g_.constant(0));
      default: return g_.constant(1);
    }
  }

  // c ? a : b elementwise, for values of the same structure
  Value select(int c, const Value& a, const Value& b, const std::string& what) {
    if (g_.is_const(c)) return g_.val(c) != 0 ? a : b;
    if (a.k != b.k) fail(loc, what + " has different types on the two sides of an input-dependent condition (" +
                                  kind_name(a) + " vs " + kind_name(b) + ")");
    if (a.k == VK::List || a.k == VK::Tuple) {
      if (a.items.size() != b.items.size()) fail(loc, what + " has different lengths on the two sides of a condition");
      Value r = a;
      for (std::size_t i = 0; i < a.items.size(); ++i) r.items[i] = select(c, a.items[i], b.items[i], what);
      return r;
    }
    if (a.k != VK::Arr) {
      if (a.name != b.name || a.def != b.def) fail(loc, what + " differs in kind on the two sides of a condition");
      return a;
    }
    if (a.shape != b.shape)
      fail(loc, what + " has shapes " + shape_str(a.shape) + " and " + shape_str(b.shape) +
                    " on the two sides of an input-dependent condition");
    Value r = arr(a.shape, {}, promote(a.dt, b.dt), a.py && b.py);
    for (std::size_t i = 0; i < a.size(); ++i) r.el.push_back(g_.op(ops::Select, a.el[i], b.el[i], c));
    return r;
  }

  // ----- indexing -----------------------------------------------------------------------------------------
  std::vector<IndexItem> index_items(const Expr& ix) {
    std::vector<IndexItem> items;
    auto one = [&](const Expr& e) {
      loc = {e.line, e.column};
      IndexItem it;
      it.at = loc;
      if (e.kind == Ex::Slice) {
        it.k = IndexItem::Slice;
        auto bound = [&](const Expr& x) -> std::optional<std::int64_t> {
          if (x.kind == Ex::None) return std::nullopt;
          Value v = eval(x);
          if (v.k == VK::None) return std::nullopt;
          return const_int(v, "a slice bound");
        };
        it.start = bound(e.kids[0]);
        it.stop = bound(e.kids[1]);
        it.step = bound(e.kids[2]);
        items.push_back(std::move(it));
        return;
      }
      add_index_value(eval(e), items, it.at);
    };
    if (ix.kind == Ex::Tuple)
      for (const Expr& e : ix.kids) one(e);
    else
      one(ix);
    return items;
  }
  void add_index_value(const Value& v, std::vector<IndexItem>& items, Loc at) {
    IndexItem it;
    it.at = at;
    if (v.k == VK::Ellipsis) {
      it.k = IndexItem::Ellipsis;
    } else if (v.k == VK::None) {
      it.k = IndexItem::NewAxis;
    } else if (v.k == VK::Tuple) {
      for (const Value& x : v.items) add_index_value(x, items, at);
      return;
    } else {
      const Value a = numeric(v);
      if (a.dt == DT::Float)
        fail(loc, "only integers, slices (`:`), ellipsis (`...`), None and integer arrays are valid indices");
      if (!all_const(a)) fail(loc, "an index must be a constant, not a value computed from the inputs");
      if (a.dt == DT::Bool && !a.shape.empty()) {  // boolean mask -> the indices of its true elements
        if (a.shape.size() != 1) fail(loc, "boolean masks of more than one dimension are not supported");
        it.k = IndexItem::Array;
        for (std::size_t i = 0; i < a.size(); ++i)
          if (g_.val(a.el[i]) != 0) it.vals.push_back(static_cast<std::int64_t>(i));
        it.shape = {static_cast<int>(it.vals.size())};
        it.i = -1;  // marks a mask (its length is checked against the axis)
        it.start = static_cast<std::int64_t>(a.size());
      } else if (a.shape.empty()) {
        it.k = IndexItem::Int;
        it.i = static_cast<std::int64_t>(g_.val(a.el[0]));
      } else {
        it.k = IndexItem::Array;
        it.shape = a.shape;
        for (int e : a.el) it.vals.push_back(static_cast<std::int64_t>(g_.val(e)));
      }
    }
    items.push_back(std::move(it));
  }

  std::int64_t normalize(std::int64_t i, int dim, std::size_t axis, bool kp) {
    if (i < -dim || i >= dim) {
      if (kp && axis == 0)
        fail(loc, "keypoint index " + std::to_string(i) + " is out of range: " + keypoint_range(dim));
      fail(loc, "index " + std::to_string(i) + " is out of bounds for axis " + std::to_string(axis) + " with size " +
                    std::to_string(dim));
    }
    return i < 0 ? i + dim : i;
  }

  // A slice of the keypoint axis (`dim` keypoints) must name existing rows and select at least one (NumPy would
  // clip its bounds and give an empty array, whose mean is NaN).
  void check_keypoint_slice(const IndexItem& it, int dim, int len) {
    auto bound = [](const std::optional<std::int64_t>& b) { return b ? std::to_string(*b) : std::string(); };
    const std::string text =
        "keypoints[" + bound(it.start) + ":" + bound(it.stop) + (it.step ? ":" + bound(it.step) : "") + "]";
    for (const auto& b : {it.start, it.stop})
      if (b && (*b < -dim || *b > dim)) fail(loc, "slice " + text + " is out of range: " + keypoint_range(dim));
    if (len == 0) fail(loc, "slice " + text + " selects no keypoints: " + keypoint_range(dim));
  }

  // NumPy indexing on a static shape: the result's shape and, per result element, the flat source position.
  // `basic` is true when the result is a view (no integer arrays).
  std::pair<std::vector<int>, std::vector<std::size_t>> index_positions(const std::vector<int>& shape,
                                                                        std::vector<IndexItem> items, bool kp,
                                                                        bool* basic) {
    int consumed = 0, ellipses = 0;
    for (const IndexItem& it : items) {
      if (it.k == IndexItem::Ellipsis) ++ellipses;
      else if (it.k != IndexItem::NewAxis) ++consumed;
    }
    if (ellipses > 1) fail(loc, "an index can only have a single ellipsis ('...')");
    if (consumed > static_cast<int>(shape.size()))
      fail(loc, "too many indices for array: array is " + std::to_string(shape.size()) + "-dimensional, but " +
                    std::to_string(consumed) + " were indexed");
    {  // expand the ellipsis / pad with full slices
      std::vector<IndexItem> full;
      IndexItem all;
      all.k = IndexItem::Slice;
      for (IndexItem& it : items) {
        if (it.k == IndexItem::Ellipsis) {
          for (int i = 0; i < static_cast<int>(shape.size()) - consumed; ++i) full.push_back(all);
          consumed = static_cast<int>(shape.size());
        } else {
          full.push_back(std::move(it));
        }
      }
      for (int i = consumed; i < static_cast<int>(shape.size()); ++i) full.push_back(all);
      items = std::move(full);
    }
    bool any_array = false;
    for (const IndexItem& it : items) any_array |= it.k == IndexItem::Array;
    *basic = !any_array;
    // per item: source axis (or -1), and for slices their (start, step, len)
    struct Axis {
      int src = -1;
      bool adv = false;
      std::int64_t start = 0, step = 1;
      int len = 1;
    };
    std::vector<Axis> ax(items.size());
    std::vector<std::vector<int>> adv_shapes;
    int src = 0;
    for (std::size_t k = 0; k < items.size(); ++k) {
      IndexItem& it = items[k];
      loc = it.at;
      if (it.k == IndexItem::NewAxis) continue;
      ax[k].src = src;
      const int dim = shape[static_cast<std::size_t>(src)];
      if (it.k == IndexItem::Slice) {
        const std::int64_t step = it.step.value_or(1);
        if (step == 0) fail(loc, "slice step cannot be zero");
        const std::int64_t lower = step > 0 ? 0 : -1, upper = step > 0 ? dim : dim - 1;
        auto clampb = [&](std::optional<std::int64_t> v, std::int64_t dflt) {
          if (!v) return dflt;
          std::int64_t x = *v;
          if (x < 0) x = std::max(x + dim, lower);
          else x = std::min(x, upper);
          return x;
        };
        const std::int64_t start = clampb(it.start, step > 0 ? lower : upper);
        const std::int64_t stop = clampb(it.stop, step > 0 ? upper : lower);
        std::int64_t len = step > 0 ? (stop - start + step - 1) / step : (start - stop - step - 1) / (-step);
        ax[k].start = start;
        ax[k].step = step;
        ax[k].len = static_cast<int>(std::max<std::int64_t>(0, len));
        if (kp && src == 0) check_keypoint_slice(it, dim, ax[k].len);
      } else if (it.k == IndexItem::Int) {
        it.i = normalize(it.i, dim, static_cast<std::size_t>(src), kp);
        if (any_array) {
          ax[k].adv = true;
          it.k = IndexItem::Array;
          it.vals = {it.i};
          it.shape = {};
          adv_shapes.push_back({});
        }
      } else {  // Array
        if (it.i == -1 && it.start && *it.start != dim)
          fail(loc, "boolean index did not match indexed array along axis " + std::to_string(src) + "; size of axis is " +
                        std::to_string(dim) + " but size of boolean index is " + std::to_string(*it.start));
        for (std::int64_t& v : it.vals) v = normalize(v, dim, static_cast<std::size_t>(src), kp);
        if (kp && src == 0 && it.vals.empty()) fail(loc, "this index selects no keypoints: " + keypoint_range(dim));
        ax[k].adv = true;
        adv_shapes.push_back(it.shape);
      }
      ++src;
    }
    std::vector<int> bshape;
    for (const auto& s : adv_shapes) bshape = broadcast_shape(bshape, s);
    // advanced indices adjacent -> their dims replace them in place, otherwise they go first
    int first_adv = -1, last_adv = -1;
    for (std::size_t k = 0; k < items.size(); ++k)
      if (ax[k].adv) {
        if (first_adv < 0) first_adv = static_cast<int>(k);
        last_adv = static_cast<int>(k);
      }
    bool adjacent = true;
    for (int k = first_adv; k >= 0 && k <= last_adv; ++k) adjacent &= ax[static_cast<std::size_t>(k)].adv;
    // output axes: list of (item k, or -2 for the advanced block)
    std::vector<int> out_axes;
    std::vector<int> out_shape;
    auto put_adv = [&] {
      out_axes.push_back(-2);
      out_shape.insert(out_shape.end(), bshape.begin(), bshape.end());
    };
    if (first_adv >= 0 && !adjacent) put_adv();
    for (std::size_t k = 0; k < items.size(); ++k) {
      if (ax[k].adv) {
        if (adjacent && static_cast<int>(k) == first_adv) put_adv();
        continue;
      }
      if (items[k].k == IndexItem::Int) continue;
      out_axes.push_back(static_cast<int>(k));
      out_shape.push_back(items[k].k == IndexItem::NewAxis ? 1 : ax[k].len);
    }
    const std::size_t n = numel(out_shape);
    check_size(n);
    std::vector<std::size_t> src_strides(shape.size());
    {
      std::size_t st = 1;
      for (std::size_t d = shape.size(); d-- > 0;) {
        src_strides[d] = st;
        st *= static_cast<std::size_t>(shape[d]);
      }
    }
    std::vector<std::vector<std::size_t>> adv_idx(items.size());
    for (std::size_t k = 0; k < items.size(); ++k)
      if (ax[k].adv) adv_idx[k] = broadcast_index(items[k].shape, bshape);
    std::vector<std::size_t> pos(n);
    std::vector<int> m(out_shape.size(), 0);
    for (std::size_t f = 0; f < n; ++f) {
      // decode: walk out_axes, consuming out dims
      std::size_t d = 0, adv_flat = 0;
      std::vector<std::int64_t> item_pos(items.size(), 0);
      for (int oa : out_axes) {
        if (oa == -2) {
          std::size_t fl = 0;
          for (std::size_t j = 0; j < bshape.size(); ++j) fl = fl * static_cast<std::size_t>(bshape[j]) + static_cast<std::size_t>(m[d + j]);
          adv_flat = fl;
          d += bshape.size();
        } else {
          item_pos[static_cast<std::size_t>(oa)] = m[d++];
        }
      }
      std::size_t p = 0;
      for (std::size_t k = 0; k < items.size(); ++k) {
        if (ax[k].src < 0) continue;
        std::int64_t s;
        if (ax[k].adv) s = items[k].vals[adv_idx[k][adv_flat]];
        else if (items[k].k == IndexItem::Int) s = items[k].i;
        else s = ax[k].start + ax[k].step * item_pos[k];
        p += src_strides[static_cast<std::size_t>(ax[k].src)] * static_cast<std::size_t>(s);
      }
      pos[f] = p;
      for (std::size_t j = out_shape.size(); j-- > 0;) {
        if (++m[j] < out_shape[j]) break;
        m[j] = 0;
      }
    }
    return {out_shape, pos};
  }

  Value subscript(const Value& base, const Expr& ix) {
    if (base.k == VK::List || base.k == VK::Tuple) {
      std::vector<IndexItem> items = index_items(ix);
      if (items.size() != 1) fail(loc, std::string(kind_name(base)) + " indices must be a single integer or slice");
      const int n = static_cast<int>(base.items.size());
      IndexItem& it = items[0];
      if (it.k == IndexItem::Int) return base.items[static_cast<std::size_t>(normalize(it.i, n, 0, false))];
      if (it.k != IndexItem::Slice) fail(loc, std::string(kind_name(base)) + " indices must be integers or slices");
      bool basic;
      auto [shape, pos] = index_positions({n}, {it}, false, &basic);
      Value r = base;
      r.items.clear();
      for (std::size_t p : pos) r.items.push_back(base.items[p]);
      return r;
    }
    if (base.k != VK::Arr) fail(loc, std::string("'") + kind_name(base) + "' object is not subscriptable");
    if (base.shape.empty()) fail(loc, "invalid index to a scalar");
    bool basic;
    auto [shape, pos] = index_positions(base.shape, index_items(ix), base.name == "keypoints", &basic);
    Value r = arr(shape, {}, base.dt);
    for (std::size_t p : pos) r.el.push_back(base.el[p]);
    r.view = basic && !shape.empty();
    return r;
  }

  // ----- NumPy functions ----------------------------------------------------------------------------------
  enum class Red { Sum, Mean, Max, Min };
  std::optional<int> axis_arg(const Value* v, std::size_t ndim) {
    if (!v || v->k == VK::None) return std::nullopt;
    std::int64_t a = const_int(*v, "axis");
    const auto n = static_cast<std::int64_t>(ndim);
    if (a < -n || a >= n)
      fail(loc, "axis " + std::to_string(a) + " is out of bounds for array of dimension " + std::to_string(ndim));
    return static_cast<int>(a < 0 ? a + n : a);
  }
  Value reduce(Value x, std::optional<int> axis, Red r) {
    x = numeric(x);
    std::vector<int> shape = x.shape;
    if (!axis) {
      shape = {static_cast<int>(x.size())};
      axis = 0;
    }
    const auto ax = static_cast<std::size_t>(*axis);
    const int len = shape[ax];
    if (len == 0 && (r == Red::Max || r == Red::Min))
      fail(loc, "zero-size array to reduction operation which has no identity");
    std::size_t inner = 1;
    for (std::size_t d = ax + 1; d < shape.size(); ++d) inner *= static_cast<std::size_t>(shape[d]);
    std::size_t outer = 1;
    for (std::size_t d = 0; d < ax; ++d) outer *= static_cast<std::size_t>(shape[d]);
    if (len == 0 && r == Red::Mean && outer * inner > 0)
      fail(loc, "mean of an empty array (axis " + std::to_string(ax) + " of shape " + shape_str(shape) +
                    "): NaN for every input");
    std::vector<int> out_shape = shape;
    out_shape.erase(out_shape.begin() + static_cast<std::ptrdiff_t>(ax));
    const bool intsum = (r == Red::Sum) && x.dt != DT::Float;
    Value out = arr(out_shape, {}, r == Red::Mean ? DT::Float : intsum ? DT::Int : x.dt);
    for (std::size_t o = 0; o < outer; ++o)
      for (std::size_t i = 0; i < inner; ++i) {
        int acc = len == 0 ? g_.constant(0) : x.el[(o * static_cast<std::size_t>(len)) * inner + i];
        for (int j = 1; j < len; ++j) {
          const int e = x.el[(o * static_cast<std::size_t>(len) + static_cast<std::size_t>(j)) * inner + i];
          acc = g_.op(r == Red::Max ? ops::Maximum : r == Red::Min ? ops::Minimum : ops::Add, acc, e);
        }
        if (r == Red::Mean) acc = g_.op(ops::Div, acc, g_.constant(len));
        out.el.push_back(acc);
      }
    return out;
  }
  Value norm(Value x, const Value* ord, std::optional<int> axis) {
    x = as_float(numeric(x));
    int o = 2;  // 2 (Euclidean / Frobenius), 1, or 0 for inf
    if (ord && ord->k != VK::None) {
      const Value a = numeric(*ord);
      if (!a.scalar() || !g_.is_const(a.el[0])) fail(loc, "ord must be a constant");
      const double v = g_.val(a.el[0]);
      if (v == 1) o = 1;
      else if (v == std::numeric_limits<double>::infinity()) o = 0;
      else if (v != 2) fail(loc, "np.linalg.norm: only ord=None, 1, 2 and np.inf are supported");
      if (x.shape.size() != 1 && !axis) fail(loc, "np.linalg.norm: ord is supported for vectors only");
    }
    if (o == 2) {
      Value sq = map1(x, ops::Square);
      return map1(reduce(sq, axis, Red::Sum), ops::Sqrt);
    }
    Value a = map1(x, ops::Abs);
    return reduce(a, axis, o == 1 ? Red::Sum : Red::Max);
  }
  int dot_elems(const std::vector<int>& a, const std::vector<int>& b) {
    int acc = g_.op(ops::Mul, a[0], b[0]);
    for (std::size_t i = 1; i < a.size(); ++i) acc = g_.op(ops::Add, acc, g_.op(ops::Mul, a[i], b[i]));
    return acc;
  }
  Value matmul(Value a, Value b, bool allow_scalars) {
    a = numeric(a);
    b = numeric(b);
    const DT dt = promote(promote(a.dt, b.dt), DT::Int);
    if (a.shape.empty() || b.shape.empty()) {
      if (!allow_scalars) fail(loc, "matmul: input operand does not have enough dimensions (use * for scalars)");
      return map2(a, b, dt, [&](int x, int y) { return g_.op(ops::Mul, x, y); });
    }
    if (a.shape.size() > 2 || b.shape.size() > 2) fail(loc, "dot/matmul of arrays with more than 2 dimensions is not supported");
    const int n = a.shape.back();
    const int kb = b.shape.size() == 1 ? b.shape[0] : b.shape[0];
    if (n != kb)
      fail(loc, "shapes " + shape_str(a.shape) + " and " + shape_str(b.shape) + " not aligned: " + std::to_string(n) +
                    " (dim " + std::to_string(a.shape.size() - 1) + ") != " + std::to_string(kb) + " (dim 0)");
    if (n == 0) fail(loc, "dot/matmul of empty arrays is not supported");
    const int rows = a.shape.size() == 2 ? a.shape[0] : 1, cols = b.shape.size() == 2 ? b.shape[1] : 1;
    std::vector<int> shape;
    if (a.shape.size() == 2) shape.push_back(rows);
    if (b.shape.size() == 2) shape.push_back(cols);
    Value r = arr(shape, {}, dt);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) {
        std::vector<int> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k) {
          x[static_cast<std::size_t>(k)] = a.el[static_cast<std::size_t>(i * n + k)];
          y[static_cast<std::size_t>(k)] = b.el[static_cast<std::size_t>(k * cols + j)];
        }
        r.el.push_back(dot_elems(x, y));
      }
    check_size(r.size());
    return r;
  }
  Value cross(Value a, Value b) {
    a = numeric(a);
    b = numeric(b);
    if (a.shape.empty() || b.shape.empty() || (a.shape.back() != 2 && a.shape.back() != 3) ||
        (b.shape.back() != 2 && b.shape.back() != 3))
      fail(loc, "incompatible dimensions for cross product (dimension must be 2 or 3)");
    const int na = a.shape.back(), nb = b.shape.back();
    std::vector<int> la(a.shape.begin(), a.shape.end() - 1), lb(b.shape.begin(), b.shape.end() - 1);
    const std::vector<int> lead = broadcast_shape(la, lb);
    const auto ia = broadcast_index(la, lead), ib = broadcast_index(lb, lead);
    const DT dt = promote(promote(a.dt, b.dt), DT::Int);
    std::vector<int> shape = lead;
    const bool scalar_z = na == 2 && nb == 2;
    if (!scalar_z) shape.push_back(3);
    Value r = arr(shape, {}, dt);
    const int zero = g_.constant(0);
    for (std::size_t f = 0; f < ia.size(); ++f) {
      auto A = [&](int i) { return i < na ? a.el[ia[f] * static_cast<std::size_t>(na) + static_cast<std::size_t>(i)] : zero; };
      auto B = [&](int i) { return i < nb ? b.el[ib[f] * static_cast<std::size_t>(nb) + static_cast<std::size_t>(i)] : zero; };
      auto term = [&](int i, int j) { return g_.op(ops::Sub, g_.op(ops::Mul, A(i), B(j)), g_.op(ops::Mul, A(j), B(i))); };
      if (scalar_z) {
        r.el.push_back(term(0, 1));
      } else if (na == 2 || nb == 2) {  // numpy's formulas with the missing z component = 0
        r.el.push_back(na == 2 ? g_.op(ops::Mul, A(1), B(2)) : g_.op(ops::Neg, g_.op(ops::Mul, A(2), B(1))));
        r.el.push_back(na == 2 ? g_.op(ops::Neg, g_.op(ops::Mul, A(0), B(2))) : g_.op(ops::Mul, A(2), B(0)));
        r.el.push_back(term(0, 1));
      } else {
        r.el.push_back(term(1, 2));
        r.el.push_back(term(2, 0));
        r.el.push_back(term(0, 1));
      }
    }
    return r;
  }
  Value stack(const Value& seq, int mode) {  // 0 stack(axis 0), 1 vstack, 2 hstack / concatenate
    if (seq.k != VK::List && seq.k != VK::Tuple) fail(loc, "expected a list or tuple of arrays");
    std::vector<Value> parts;
    for (const Value& v : seq.items) parts.push_back(numeric(v));
    if (parts.empty()) fail(loc, "need at least one array to stack");
    if (mode == 0) return to_array(seq);
    if (mode == 1)
      for (Value& p : parts)
        if (p.shape.size() < 2) p.shape.insert(p.shape.begin(), p.shape.empty() ? 2 : 1, 1), p.shape.resize(2, 1);
    for (Value& p : parts)
      if (p.shape.empty()) p.shape = {1};
    std::vector<int> shape = parts[0].shape;
    int total = 0;
    DT dt = DT::Bool;
    for (const Value& p : parts) {
      if (p.shape.size() != shape.size() || !std::equal(p.shape.begin() + 1, p.shape.end(), shape.begin() + 1))
        fail(loc, "all the input array dimensions except for the concatenation axis must match exactly");
      total += p.shape[0];
      dt = promote(dt, p.dt);
    }
    shape[0] = total;
    Value r = arr(shape, {}, dt);
    for (const Value& p : parts) r.el.insert(r.el.end(), p.el.begin(), p.el.end());
    check_size(r.size());
    return r;
  }
  Value filled(const Value& shape_v, double fill) {
    std::vector<int> shape;
    if (shape_v.k == VK::List || shape_v.k == VK::Tuple) {
      for (const Value& d : shape_v.items) shape.push_back(static_cast<int>(const_int(d, "a shape entry")));
    } else {
      shape.push_back(static_cast<int>(const_int(shape_v, "the shape")));
    }
    for (int d : shape)
      if (d < 0) fail(loc, "negative dimensions are not allowed");
    check_size(numel(shape));
    return arr(shape, std::vector<int>(numel(shape), g_.constant(fill)), DT::Float);
  }

  const Value* kwarg(const Kwargs& kw, const std::string& name) {
    for (const auto& [k, v] : kw)
      if (k == name) return &v;
    return nullptr;
  }
  void allow_kwargs(const Kwargs& kw, std::initializer_list<const char*> ok, const std::string& fn) {
    for (const auto& [k, v] : kw) {
      bool hit = false;
      for (const char* o : ok) hit |= k == o;
      if (!hit) fail(loc, fn + "() got an unsupported keyword argument '" + k + "'");
    }
  }
  void nargs(const std::vector<Value>& a, std::size_t lo, std::size_t hi, const std::string& fn) {
    if (a.size() < lo || a.size() > hi)
      fail(loc, fn + "() takes " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                    " positional arguments but " + std::to_string(a.size()) + " were given");
  }

  std::vector<Value> iterate(const Value& v) {
    if (v.k == VK::List || v.k == VK::Tuple) return v.items;
    if (v.k == VK::Arr) {
      if (v.shape.empty()) fail(loc, "iteration over a 0-d array or a scalar");
      std::vector<Value> rows;
      const std::size_t inner = v.size() / static_cast<std::size_t>(std::max(1, v.shape[0]));
      for (int i = 0; i < v.shape[0]; ++i) {
        Value r = arr(std::vector<int>(v.shape.begin() + 1, v.shape.end()), {}, v.dt);
        r.el.assign(v.el.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(i) * inner),
                    v.el.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(i + 1) * inner));
        r.view = !r.shape.empty();
        rows.push_back(std::move(r));
      }
      return rows;
    }
    fail(loc, std::string("'") + kind_name(v) + "' object is not iterable");
  }
  Value list_of(std::vector<Value> items, VK k = VK::List) {
    check_size(items.size());
    Value r;
    r.k = k;
    r.items = std::move(items);
    return r;
  }

  Value py_minmax(const std::vector<Value>& args, bool is_max, const std::string& fn) {
    std::vector<Value> items = args.size() == 1 ? iterate(args[0]) : args;
    if (items.empty()) fail(loc, fn + "() arg is an empty sequence");
    Value acc = numeric(items[0]);
    for (std::size_t i = 1; i < items.size(); ++i) {
      Value x = numeric(items[i]);
      if (acc.size() != 1 || x.size() != 1)
        fail(loc, fn + "() of arrays is ambiguous; use np." + (is_max ? "maximum" : "minimum") + " or np." + fn);
      // Python keeps the first extreme: replace only when strictly greater (max) / smaller (min)
      const int c = g_.op(is_max ? ops::Gt : ops::Lt, x.el[0], acc.el[0]);
      Value r = select(c, x, acc, fn + "()");
      if (g_.is_const(c)) {
        acc = r;
      } else {
        r.dt = promote(acc.dt, x.dt);
        r.py = acc.py && x.py;
        acc = r;
      }
    }
    return acc;
  }

  Value call_builtin(const std::string& fn, std::vector<Value> a, const Kwargs& kw) {
    const std::string np = fn.rfind("np.", 0) == 0 ? fn.substr(3) : "";
    if (np.empty()) {
      if (fn == "get_grasping_cost_by_keypoint_idx") {
        allow_kwargs(kw, {}, fn);
        nargs(a, 1, 1, fn);
        const std::int64_t i = const_int(a[0], "the keypoint index of get_grasping_cost_by_keypoint_idx");
        const int k = g_.num_keypoints();
        if (i < 0 || i >= k)
          fail(loc, "keypoint index " + std::to_string(i) + " is out of range: " + std::to_string(k) +
                        " keypoints (indices 0.." + std::to_string(k - 1) + ")");
        max_grasp = std::max(max_grasp, static_cast<int>(i));
        Value r = arr({}, {g_.op(ops::Grasp, static_cast<int>(i))}, DT::Int, true);
        return r;
      }
      if (fn == "abs") return (nargs(a, 1, 1, fn), keep_py(a[0], map1(numeric(a[0]), ops::Abs, numeric(a[0]).dt)));
      if (fn == "min" || fn == "max") {
        allow_kwargs(kw, {}, fn);
        if (a.empty()) fail(loc, fn + " expected at least 1 argument, got 0");
        return py_minmax(a, fn == "max", fn);
      }
      if (fn == "sum") {
        nargs(a, 1, 2, fn);
        Value acc = a.size() == 2 ? a[1] : cscalar(0, DT::Int, true);
        for (const Value& x : iterate(a[0])) acc = binop('+', acc, x);
        return acc;
      }
      if (fn == "len") {
        nargs(a, 1, 1, fn);
        if (a[0].k == VK::List || a[0].k == VK::Tuple) return cscalar(static_cast<double>(a[0].items.size()), DT::Int, true);
        if (a[0].k == VK::Arr && !a[0].shape.empty()) return cscalar(a[0].shape[0], DT::Int, true);
        fail(loc, std::string("object of type '") + kind_name(a[0]) + "' has no len()");
      }
      if (fn == "float" || fn == "int" || fn == "bool") {
        nargs(a, 1, 1, fn);
        Value x = numeric(a[0]);
        if (x.size() != 1) fail(loc, "only arrays of one element can be converted to Python scalars");
        if (fn == "float") return arr({}, {x.el[0]}, DT::Float, true);
        if (fn == "bool") return arr({}, {truth(x)}, DT::Bool, true);
        if (!g_.is_const(x.el[0])) fail(loc, "int() of a value computed from the inputs is not supported");
        const double v = std::trunc(g_.val(x.el[0]));
        if (!std::isfinite(v) || std::fabs(v) > 9e15) fail(loc, "int() of a non-finite or huge value");
        return cscalar(v, DT::Int, true);
      }
      if (fn == "pow") return (nargs(a, 2, 2, fn), binop('p', a[0], a[1]));
      if (fn == "range") {
        nargs(a, 1, 3, fn);
        std::int64_t start = 0, stop, step = 1;
        if (a.size() == 1) {
          stop = const_int(a[0], "range()'s argument");
        } else {
          start = const_int(a[0], "range()'s start");
          stop = const_int(a[1], "range()'s stop");
          if (a.size() == 3) step = const_int(a[2], "range()'s step");
        }
        if (step == 0) fail(loc, "range() arg 3 must not be zero");
        std::vector<Value> items;
        for (std::int64_t i = start; step > 0 ? i < stop : i > stop; i += step) {
          if (items.size() >= kMaxElements) check_size(kMaxElements + 1);
          items.push_back(cscalar(static_cast<double>(i), DT::Int, true));
        }
        return list_of(std::move(items));
      }
      if (fn == "zip") {
        std::vector<std::vector<Value>> its;
        std::size_t n = SIZE_MAX;
        for (const Value& v : a) {
          its.push_back(iterate(v));
          n = std::min(n, its.back().size());
        }
        std::vector<Value> out;
        for (std::size_t i = 0; its.size() && i < n; ++i) {
          std::vector<Value> t;
          for (auto& it : its) t.push_back(it[i]);
          out.push_back(list_of(std::move(t), VK::Tuple));
        }
        return list_of(std::move(out));
      }
      if (fn == "enumerate") {
        nargs(a, 1, 2, fn);
        std::int64_t start = a.size() == 2 ? const_int(a[1], "enumerate()'s start") : 0;
        std::vector<Value> out;
        for (Value& v : iterate(a[0]))
          out.push_back(list_of({cscalar(static_cast<double>(start++), DT::Int, true), v}, VK::Tuple));
        return list_of(std::move(out));
      }
      if (fn == "list" || fn == "tuple") {
        nargs(a, 0, 1, fn);
        return list_of(a.empty() ? std::vector<Value>{} : iterate(a[0]), fn == "list" ? VK::List : VK::Tuple);
      }
      fail(loc, "'" + fn + "' is not supported");
    }
    // ----- np.* -----
    auto unary = [&](ops::Op o) {
      allow_kwargs(kw, {}, fn);
      nargs(a, 1, 1, fn);
      return map1(as_float(numeric(a[0])), o);
    };
    if (np == "array" || np == "asarray") {
      allow_kwargs(kw, {"dtype"}, fn);
      nargs(a, 1, 1, fn);
      Value r = to_array(a[0]);
      r.py = false;
      r.view = np == "asarray" && a[0].k == VK::Arr && a[0].view;
      if (const Value* d = kwarg(kw, "dtype")) {
        if (d->k == VK::Builtin && (d->name == "float" || d->name == "np.float64")) r.dt = DT::Float;
        else fail(loc, "only dtype=float / np.float64 is supported");
      }
      return r;
    }
    if (np == "zeros" || np == "ones") {
      allow_kwargs(kw, {"dtype"}, fn);
      nargs(a, 1, 1, fn);
      return filled(a[0], np == "ones" ? 1.0 : 0.0);
    }
    if (np == "float64") {
      nargs(a, 1, 1, fn);
      Value r = as_float(numeric(a[0]));
      r.py = false;
      return r;
    }
    if (np == "linalg.norm") {
      allow_kwargs(kw, {"axis", "ord"}, fn);
      nargs(a, 1, 2, fn);
      const Value x = numeric(a[0]);
      const Value* ord = a.size() == 2 ? &a[1] : kwarg(kw, "ord");
      return norm(x, ord, axis_arg(kwarg(kw, "axis"), x.shape.size()));
    }
    if (np == "mean" || np == "sum" || np == "max" || np == "min" || np == "amax" || np == "amin") {
      allow_kwargs(kw, {"axis"}, fn);
      nargs(a, 1, 2, fn);
      const Value x = numeric(a[0]);
      const Value* ax = a.size() == 2 ? &a[1] : kwarg(kw, "axis");
      const Red r = np == "mean" ? Red::Mean : np == "sum" ? Red::Sum : (np == "max" || np == "amax") ? Red::Max : Red::Min;
      return reduce(x, axis_arg(ax, x.shape.size()), r);
    }
    if (np == "dot" || np == "matmul") {
      nargs(a, 2, 2, fn);
      return matmul(a[0], a[1], np == "dot");
    }
    if (np == "cross") {
      nargs(a, 2, 2, fn);
      return cross(a[0], a[1]);
    }
    if (np == "maximum" || np == "minimum") {
      nargs(a, 2, 2, fn);
      const Value x = numeric(a[0]), y = numeric(a[1]);
      const ops::Op o = np == "maximum" ? ops::Maximum : ops::Minimum;
      Value r = map2(x, y, promote(x.dt, y.dt), [&](int p, int q) { return g_.op(o, p, q); });
      r.py = false;
      return r;
    }
    if (np == "clip") {
      nargs(a, 3, 3, fn);
      const Value x = numeric(a[0]);
      Value lo = map2(x, numeric(a[1]), DT::Float, [&](int p, int q) { return g_.op(ops::Maximum, p, q); });
      Value r = map2(lo, numeric(a[2]), DT::Float, [&](int p, int q) { return g_.op(ops::Minimum, p, q); });
      r.dt = promote(promote(x.dt, numeric(a[1]).dt), numeric(a[2]).dt);
      r.py = false;
      return r;
    }
    if (np == "arctan2") {
      nargs(a, 2, 2, fn);
      Value r = map2(numeric(a[0]), numeric(a[1]), DT::Float, [&](int p, int q) { return g_.op(ops::Atan2, p, q); });
      r.py = false;
      return r;
    }
    if (np == "abs" || np == "absolute") {
      nargs(a, 1, 1, fn);
      const Value x = numeric(a[0]);
      return map1(x, ops::Abs, x.dt);
    }
    if (np == "sign") {
      nargs(a, 1, 1, fn);
      const Value x = numeric(a[0]);
      return map1(x, ops::Sign, x.dt);
    }
    if (np == "square") {
      nargs(a, 1, 1, fn);
      const Value x = numeric(a[0]);
      return map1(x, ops::Square, promote(x.dt, DT::Int));
    }
    static const std::map<std::string, ops::Op> unaries{{"sqrt", ops::Sqrt},   {"sin", ops::Sin},    {"cos", ops::Cos},
                                                        {"tan", ops::Tan},     {"arcsin", ops::Asin}, {"arccos", ops::Acos},
                                                        {"arctan", ops::Atan}, {"exp", ops::Exp},    {"log", ops::Log}};
    if (auto it = unaries.find(np); it != unaries.end()) return unary(it->second);
    if (np == "degrees" || np == "rad2deg" || np == "radians" || np == "deg2rad") {
      nargs(a, 1, 1, fn);
      const double f = (np == "degrees" || np == "rad2deg") ? 180.0 / M_PI : M_PI / 180.0;
      Value x = as_float(numeric(a[0]));
      Value r = arr(x.shape, {}, DT::Float);
      for (int e : x.el) r.el.push_back(g_.op(ops::Mul, e, g_.constant(f)));
      return r;
    }
    if (np == "stack" || np == "vstack") {
      allow_kwargs(kw, {}, fn);
      nargs(a, 1, 1, fn);
      return stack(a[0], np == "stack" ? 0 : 1);
    }
    if (np == "hstack" || np == "concatenate") {
      allow_kwargs(kw, {}, fn);
      nargs(a, 1, 1, fn);
      return stack(a[0], 2);
    }
    fail(loc, "'" + fn + "' is not supported");
  }
  static Value keep_py(const Value& in, Value out) {
    out.py = in.k == VK::Arr && in.py;
    return out;
  }

  Value call_method(const Value& m, std::vector<Value> a, const Kwargs& kw) {
    const Value& self = m.items[0];
    const std::string& n = m.name;
    if (n == "copy") {
      Value r = self;
      r.view = false;
      return r;
    }
    if (n == "flatten") {
      Value r = self;
      r.shape = {static_cast<int>(self.size())};
      r.view = false;
      return r;
    }
    if (n == "dot") {
      nargs(a, 1, 1, "dot");
      return matmul(self, a[0], true);
    }
    std::vector<Value> args{self};
    args.insert(args.end(), a.begin(), a.end());
    return call_builtin("np." + n, std::move(args), kw);
  }

  Value attribute(const Value& base, const std::string& attr) {
    if (base.k == VK::Module) {
      if (base.name == "np") {
        if (attr == "pi") return cscalar(M_PI, DT::Float, false);
        if (attr == "e") return cscalar(M_E, DT::Float, false);
        if (attr == "inf") return cscalar(std::numeric_limits<double>::infinity(), DT::Float, false);
        if (attr == "newaxis") return Value{};
        if (attr == "linalg") {
          Value r;
          r.k = VK::Module;
          r.name = "np.linalg";
          return r;
        }
        if (np_functions().count(attr)) {
          Value r;
          r.k = VK::Builtin;
          r.name = "np." + attr;
          return r;
        }
      } else if (attr == "norm") {
        Value r;
        r.k = VK::Builtin;
        r.name = "np.linalg.norm";
        return r;
      }
      fail(loc, "'" + base.name + "." + attr + "' is not in the supported NumPy subset");
    }
    if (base.k == VK::Arr && !base.py) {
      if (attr == "T") {
        Value r = base;
        if (base.shape.size() == 2) {
          const int rows = base.shape[0], cols = base.shape[1];
          r.shape = {cols, rows};
          for (int i = 0; i < rows; ++i)
            for (int j = 0; j < cols; ++j)
              r.el[static_cast<std::size_t>(j * rows + i)] = base.el[static_cast<std::size_t>(i * cols + j)];
        } else if (base.shape.size() > 2) {
          fail(loc, ".T of arrays with more than 2 dimensions is not supported");
        }
        r.view = !r.shape.empty();
        return r;
      }
      if (attr == "shape") {
        std::vector<Value> d;
        for (int s : base.shape) d.push_back(cscalar(s, DT::Int, true));
        return list_of(std::move(d), VK::Tuple);
      }
      if (attr == "ndim") return cscalar(static_cast<double>(base.shape.size()), DT::Int, true);
      if (attr == "size") return cscalar(static_cast<double>(base.size()), DT::Int, true);
      if (attr == "mean" || attr == "max" || attr == "min" || attr == "sum" || attr == "copy" || attr == "dot" ||
          attr == "flatten") {
        Value m;
        m.k = VK::Method;
        m.name = attr;
        m.items.push_back(base);
        return m;
      }
    }
    fail(loc, std::string("'") + kind_name(base) + "' has no supported attribute '" + attr + "'");
  }

  // ----- expressions --------------------------------------------------------------------------------------
  Value lookup(const std::string& n, const Expr& e) {
    if (frame_) {
      auto it = frame_->env.find(n);
      if (it != frame_->env.end()) return it->second;
    }
    auto it = globals_.find(n);
    if (it != globals_.end()) return import_global(it->second);
    if (builtins().count(n)) {
      Value r;
      r.k = VK::Builtin;
      r.name = n;
      return r;
    }
    if (n == "np") {
      Value r;
      r.k = VK::Module;
      r.name = "np";
      return r;
    }
    loc = {e.line, e.column};
    fail(loc, "name '" + n + "' is not defined");
  }
  // module-level values live in the module's graph: re-create their constants here
  Value import_global(Value v) {
    if (!globals_graph_ || globals_graph_ == &g_) return v;
    for (int& e : v.el) e = g_.constant(globals_graph_->val(e));
    for (Value& it : v.items) it = import_global(it);
    return v;
  }

  Value eval(const Expr& e) {
    loc = {e.line, e.column};
    switch (e.kind) {
      case Ex::Name: return lookup(e.name, e);
      case Ex::Int: return cscalar(static_cast<double>(e.ival), DT::Int, true);
      case Ex::Float: return cscalar(e.fval, DT::Float, true);
      case Ex::True: return cscalar(1, DT::Bool, true);
      case Ex::False: return cscalar(0, DT::Bool, true);
      case Ex::None: return Value{};
      case Ex::Ellipsis: {
        Value r;
        r.k = VK::Ellipsis;
        return r;
      }
      case Ex::Str: {
        Value r;
        r.k = VK::Str;
        r.name = e.name;
        return r;
      }
      case Ex::Tuple:
      case Ex::List: {
        std::vector<Value> items;
        for (const Expr& k : e.kids) items.push_back(eval(k));
        return list_of(std::move(items), e.kind == Ex::List ? VK::List : VK::Tuple);
      }
      case Ex::ListComp: {
        std::vector<Value> out;
        comprehension(e, 0, out);
        return list_of(std::move(out));
      }
      case Ex::Attr: {
        Value base = eval(e.kids[0]);
        loc = {e.line, e.column};
        return attribute(base, e.name);
      }
      case Ex::Call: return call(e);
      case Ex::Subscript: {
        Value base = eval(e.kids[0]);
        loc = {e.line, e.column};
        return subscript(base, e.kids[1]);
      }
      case Ex::Unary: {
        Value x = eval(e.kids[0]);
        loc = {e.line, e.column};
        if (e.op == '!') {
          const int t = truth(x);
          return arr({}, {g_.op(ops::Not, t)}, DT::Bool, true);
        }
        if (e.op == '~') fail(loc, "the ~ operator is not supported");
        x = numeric(x);
        if (e.op == '+') return x;
        if (x.dt != DT::Float && all_const(x)) return binop('-', cscalar(0, DT::Int, x.py), x);
        Value r = map1(x, ops::Neg, promote(x.dt, DT::Int));
        r.py = x.py;
        return r;
      }
      case Ex::Bin: {
        Value a = eval(e.kids[0]);
        Value b = eval(e.kids[1]);
        loc = {e.line, e.column};
        return binop(e.op, std::move(a), std::move(b));
      }
      case Ex::Compare: {
        Value left = eval(e.kids[0]);
        Value acc;
        for (std::size_t i = 0; i < e.ops.size(); ++i) {
          Value right = eval(e.kids[i + 1]);
          loc = {e.line, e.column};
          Value c = compare(e.ops[i], left, right);
          if (i == 0) {
            acc = c;
          } else {
            if (acc.size() != 1 || c.size() != 1) fail(loc, "chained comparisons of arrays are ambiguous");
            acc = arr({}, {g_.op(ops::And, acc.el[0], c.el[0])}, DT::Bool, true);
          }
          left = std::move(right);
        }
        return acc;
      }
      case Ex::BoolOp: {
        // Python: `a and b` is b if a is true else a; `a or b` is a if a is true else b
        Value acc = eval(e.kids[0]);
        for (std::size_t i = 1; i < e.kids.size(); ++i) {
          loc = {e.line, e.column};
          const int t = truth(acc);
          if (g_.is_const(t)) {
            const bool keep = (e.op == '&') ? g_.val(t) == 0 : g_.val(t) != 0;
            if (keep) return acc;
            acc = eval(e.kids[i]);
            continue;
          }
          Value b = eval(e.kids[i]);
          loc = {e.line, e.column};
          acc = e.op == '&' ? select(t, numeric(b), numeric(acc), "the result of `and`")
                            : select(t, numeric(acc), numeric(b), "the result of `or`");
        }
        return acc;
      }
      case Ex::IfExp: {
        Value c = eval(e.kids[1]);
        loc = {e.line, e.column};
        const int t = truth(c);
        if (g_.is_const(t)) return eval(g_.val(t) != 0 ? e.kids[0] : e.kids[2]);
        Value a = eval(e.kids[0]), b = eval(e.kids[2]);
        loc = {e.line, e.column};
        if (a.k == VK::Arr && b.k == VK::Arr && a.shape != b.shape) {
          fail(loc, "the two branches of a conditional expression on input-dependent values have shapes " +
                        shape_str(a.shape) + " and " + shape_str(b.shape));
        }
        if (a.k == VK::Arr && b.k == VK::Arr) {
          Value r = arr(a.shape, {}, promote(a.dt, b.dt), a.py && b.py);
          for (std::size_t i = 0; i < a.size(); ++i) r.el.push_back(g_.op(ops::Select, a.el[i], b.el[i], t));
          return r;
        }
        return select(t, a, b, "a conditional expression");
      }
      case Ex::Slice: fail(loc, "a slice is only valid inside [ ]");
      case Ex::Lambda: fail(loc, "lambda is not supported");
      case Ex::Dict: fail(loc, "dict and set literals are not supported");
      case Ex::Star: fail(loc, "starred expressions are not supported");
    }
    fail(loc, "unsupported expression");
  }

  void comprehension(const Expr& e, std::size_t level, std::vector<Value>& out) {
    if (level == e.comps.size()) {
      out.push_back(eval(e.kids[0]));
      check_size(out.size());
      return;
    }
    const syntax::Comprehension& c = e.comps[level];
    const Value it = eval(c.iter);
    for (const Value& v : iterate(it)) {
      step();
      bind(c.target, v);
      bool keep = true;
      for (const Expr& cond : c.ifs) {
        const int t = truth(eval(cond));
        loc = {cond.line, cond.column};
        if (!g_.is_const(t)) fail(loc, "a comprehension filter on input-dependent values gives a length unknown at compile time");
        keep &= g_.val(t) != 0;
      }
      if (keep) comprehension(e, level + 1, out);
    }
  }

  Value call(const Expr& e) {
    const Expr& callee = e.kids[0];
    // list.append mutates the local list in place
    if (callee.kind == Ex::Attr && callee.name == "append" && callee.kids[0].kind == Ex::Name && frame_) {
      auto it = frame_->env.find(callee.kids[0].name);
      if (it != frame_->env.end() && it->second.k == VK::List) {
        if (e.kids.size() != 2 || !e.kw.empty()) fail({e.line, e.column}, "append() takes exactly one argument");
        Value v = eval(e.kids[1]);
        it = frame_->env.find(callee.kids[0].name);
        it->second.items.push_back(std::move(v));
        loc = {e.line, e.column};
        check_size(it->second.items.size());
        return Value{};
      }
    }
    Value f = eval(callee);
    std::vector<Value> args;
    for (std::size_t i = 1; i < e.kids.size(); ++i) args.push_back(eval(e.kids[i]));
    Kwargs kw;
    for (const auto& [k, v] : e.kw) kw.emplace_back(k, eval(v));
    loc = {e.line, e.column};
    switch (f.k) {
      case VK::Builtin: return call_builtin(f.name, std::move(args), kw);
      case VK::Method: return call_method(f, std::move(args), kw);
      case VK::Fn: return call_function(*f.def, std::move(args), kw);
      default: fail(loc, std::string("'") + kind_name(f) + "' object is not callable");
    }
  }

  // ----- statements ---------------------------------------------------------------------------------------
  void step() {
    if (++steps_ > kMaxSteps)
      fail(loc, "the program is too costly: more than " + std::to_string(kMaxSteps) + " statements and loop iterations");
  }

  void bind(const Expr& target, const Value& v) {
    loc = {target.line, target.column};
    switch (target.kind) {
      case Ex::Name:
        frame_->env[target.name] = v;
        frame_->aliased.erase(target.name);
        return;
      case Ex::Tuple:
      case Ex::List: {
        const std::vector<Value> items = iterate(v);
        if (items.size() != target.kids.size())
          fail(loc, (items.size() > target.kids.size() ? "too many values to unpack (expected " : "not enough values to unpack (expected ") +
                        std::to_string(target.kids.size()) + ", got " + std::to_string(items.size()) + ")");
        for (std::size_t i = 0; i < items.size(); ++i) bind(target.kids[i], items[i]);
        return;
      }
      case Ex::Subscript: {
        const Expr& base = target.kids[0];
        if (base.kind != Ex::Name) fail(loc, "item assignment is supported only into a local variable");
        auto it = frame_->env.find(base.name);
        if (it == frame_->env.end()) fail(loc, "item assignment into '" + base.name + "', which is not a local variable");
        Value& dst = it->second;
        if (dst.view || dst.name == "keypoints" || dst.name == "end_effector")
          fail(loc, "item assignment into '" + base.name + "', a view of an input or of another array; assign into a copy (np.array(...) or .copy())");
        if (frame_->aliased.count(base.name))
          fail(loc, "item assignment into '" + base.name + "', which is also bound to another name; assign into a copy (.copy())");
        if (dst.k == VK::List) {
          std::vector<IndexItem> items = index_items(target.kids[1]);
          if (items.size() != 1 || items[0].k != IndexItem::Int) fail(loc, "list indices must be integers");
          auto& d = frame_->env.find(base.name)->second;
          d.items[static_cast<std::size_t>(normalize(items[0].i, static_cast<int>(d.items.size()), 0, false))] = v;
          return;
        }
        if (dst.k != VK::Arr || dst.shape.empty()) fail(loc, "'" + base.name + "' does not support item assignment");
        bool basic;
        const std::vector<int> dshape = dst.shape;
        const bool kp = false;
        auto [shape, pos] = index_positions(dshape, index_items(target.kids[1]), kp, &basic);
        Value src = numeric(v);
        loc = {target.line, target.column};
        Value& d = frame_->env.find(base.name)->second;
        if (d.dt != DT::Float && src.dt == DT::Float) {
          if (!all_const(src))
            fail(loc, "assigning float values into the integer array '" + base.name + "' would truncate them; create it with floats (e.g. np.zeros(3) or 0.0 literals)");
          for (int& x : src.el) x = g_.constant(std::trunc(g_.val(x)));
        }
        const std::vector<int> bs = broadcast_shape(src.shape, shape);
        if (bs != shape)
          fail(loc, "could not broadcast input array from shape " + shape_str(src.shape) + " into shape " + shape_str(shape));
        const auto si = broadcast_index(src.shape, shape);
        for (std::size_t i = 0; i < pos.size(); ++i) d.el[pos[i]] = src.el[si[i]];
        return;
      }
      case Ex::Attr: fail(loc, "attribute assignment is not supported");
      default: fail(loc, "cannot assign to this expression");
    }
  }

  Flow exec_seq(const std::vector<const Stmt*>& seq) {
    for (std::size_t i = 0; i < seq.size(); ++i) {
      const Stmt& s = *seq[i];
      if (s.kind == St::If) {
        loc = {s.line, s.column};
        step();
        warn(s, "`if` statement: the prompt asks for none; compiled as a select between both branches");
        const int t = truth(eval(s.value));
        loc = {s.line, s.column};
        if (g_.is_const(t)) {
          Flow fl = exec_list(g_.val(t) != 0 ? s.body : s.orelse);
          if (fl != Flow::Normal) return fl;
          continue;
        }
        if (contains_jump(s.body) || contains_jump(s.orelse)) {
          if (frame_->in_loop)
            fail(loc, "an `if` on input-dependent values inside a loop may not return, break or continue");
          // run each branch followed by the rest of the block to its return, then select the result
          std::vector<const Stmt*> rest(seq.begin() + static_cast<std::ptrdiff_t>(i + 1), seq.end());
          Value results[2];
          for (int b = 0; b < 2; ++b) {
            const std::vector<Stmt>& branch = b == 0 ? s.body : s.orelse;
            std::vector<const Stmt*> path;
            for (const Stmt& x : branch) path.push_back(&x);
            path.insert(path.end(), rest.begin(), rest.end());
            Frame saved = *frame_;
            const Flow fl = exec_seq(path);
            if (fl != Flow::Return) fail({s.line, s.column}, "every branch of an input-dependent `if` must end in a return");
            results[b] = frame_->ret;
            *frame_ = std::move(saved);
          }
          loc = {s.line, s.column};
          frame_->ret = select(t, results[0], results[1], "the returned value");
          return Flow::Return;
        }
        Frame before = *frame_;
        exec_list(s.body);
        Frame then_frame = std::move(*frame_);
        *frame_ = std::move(before);
        exec_list(s.orelse);
        loc = {s.line, s.column};
        Env merged;
        for (auto& [name, v] : then_frame.env) {
          auto it = frame_->env.find(name);
          if (it == frame_->env.end()) continue;  // bound on one side only: undefined afterwards
          merged[name] = select(t, v, it->second, "'" + name + "'");
        }
        frame_->env = std::move(merged);
        frame_->aliased.insert(then_frame.aliased.begin(), then_frame.aliased.end());
        continue;
      }
      const Flow fl = exec(s);
      if (fl != Flow::Normal) return fl;
    }
    return Flow::Normal;
  }
  Flow exec_list(const std::vector<Stmt>& body) {
    std::vector<const Stmt*> seq;
    for (const Stmt& s : body) seq.push_back(&s);
    return exec_seq(seq);
  }

  Flow exec(const Stmt& s) {
    loc = {s.line, s.column};
    step();
    switch (s.kind) {
      case St::Expr:
        if (s.value.kind != Ex::Str) eval(s.value);
        return Flow::Normal;
      case St::Pass: return Flow::Normal;
      case St::Break: return Flow::Break;
      case St::Continue: return Flow::Continue;
      case St::Return:
        frame_->ret = s.has_value ? eval(s.value) : Value{};
        return Flow::Return;
      case St::Import: {
        Value np;
        np.k = VK::Module;
        np.name = "np";
        frame_->env[s.alias.empty() ? "numpy" : s.alias] = np;
        return Flow::Normal;
      }
      case St::Def: {
        Value f;
        f.k = VK::Fn;
        f.def = &s;
        f.name = s.name;
        frame_->env[s.name] = f;
        return Flow::Normal;
      }
      case St::Assign: {
        const Value v = eval(s.value);
        for (const Expr& t : s.targets) {
          bind(t, v);
          if (t.kind == Ex::Name && s.value.kind == Ex::Name && (v.k == VK::Arr || v.k == VK::List)) {
            frame_->aliased.insert(t.name);
            frame_->aliased.insert(s.value.name);
          }
        }
        return Flow::Normal;
      }
      case St::AugAssign: {
        const Expr& t = s.targets[0];
        if (t.kind != Ex::Name && t.kind != Ex::Subscript) fail(loc, "augmented assignment to this target is not supported");
        const Value cur = eval(t);
        if (t.kind == Ex::Name && cur.k == VK::Arr && !cur.py && (cur.view || frame_->aliased.count(t.name)))
          fail(loc, "in-place update of '" + t.name + "', a view of another array; use `" + t.name + " = " + t.name + " ...`");
        const Value rhs = eval(s.value);
        loc = {s.line, s.column};
        Value r = binop(s.op, cur, rhs);
        if (t.kind == Ex::Name && cur.k == VK::Arr && !cur.py) r.dt = cur.dt == DT::Float ? DT::Float : r.dt;
        bind(t, r);
        return Flow::Normal;
      }
      case St::For: {
        const Value it = eval(s.value);
        const std::vector<Value> items = iterate(it);
        const bool was = frame_->in_loop;
        frame_->in_loop = true;
        Flow result = Flow::Normal;
        for (const Value& v : items) {
          step();
          bind(s.targets[0], v);
          const Flow fl = exec_list(s.body);
          if (fl == Flow::Break) break;
          if (fl == Flow::Return) {
            result = fl;
            break;
          }
        }
        frame_->in_loop = was;
        return result;
      }
      case St::If: return exec_list({});  // handled in exec_seq
      case St::Other: fail(loc, "'" + s.name + "' statements are not supported");
    }
    return Flow::Normal;
  }

  Value call_function(const Stmt& def, std::vector<Value> args, const Kwargs& kw) {
    if (std::find(stack_.begin(), stack_.end(), &def) != stack_.end())
      fail(loc, "recursive call to '" + def.name + "' is not allowed");
    if (static_cast<int>(stack_.size()) >= kMaxCallDepth) fail(loc, "helper calls nested too deeply");
    const std::size_t np = def.params.size();
    if (args.size() > np)
      fail(loc, def.name + "() takes " + std::to_string(np) + " positional arguments but " + std::to_string(args.size()) + " were given");
    std::vector<std::optional<Value>> bound(np);
    for (std::size_t i = 0; i < args.size(); ++i) bound[i] = std::move(args[i]);
    for (const auto& [k, v] : kw) {
      auto p = std::find(def.params.begin(), def.params.end(), k);
      if (p == def.params.end()) fail(loc, def.name + "() got an unexpected keyword argument '" + k + "'");
      bound[static_cast<std::size_t>(p - def.params.begin())] = v;
    }
    Frame f;
    const std::size_t first_default = np - static_cast<std::size_t>(def.num_defaults);
    for (std::size_t i = 0; i < np; ++i) {
      if (!bound[i]) {
        if (i < first_default) fail(loc, def.name + "() missing required argument '" + def.params[i] + "'");
        bound[i] = eval(def.defaults[i - first_default]);
      }
      f.env[def.params[i]] = *bound[i];
    }
    Frame* saved = frame_;
    frame_ = &f;
    stack_.push_back(&def);
    exec_list(def.body);
    stack_.pop_back();
    frame_ = saved;
    return std::move(f.ret);
  }

  // compile a constraint: parameters bound to the inputs
  Value run_constraint(const Stmt& def) {
    Value ee = arr({3}, {0, 1, 2}, DT::Float);
    ee.name = "end_effector";
    ee.view = true;
    const int k = g_.num_keypoints();
    Value kp = arr({k, 3}, {}, DT::Float);
    for (int i = 0; i < 3 * k; ++i) kp.el.push_back(3 + i);
    kp.name = "keypoints";
    kp.view = true;
    loc = {def.line, def.column};
    return call_function(def, {ee, kp}, {});
  }

  // module level: imports, constants, defs
  void run_module(const syntax::Module& m, Env& out) {
    Frame f;
    frame_ = &f;
    for (const Stmt& s : m.body) {
      loc = {s.line, s.column};
      switch (s.kind) {
        case St::Import:
        case St::Def:
        case St::Assign:
        case St::AugAssign:
        case St::Pass:
          exec(s);
          break;
        case St::Expr:
          if (s.value.kind != Ex::Str) fail(loc, "only assignments, function definitions and imports are allowed at module level");
          break;
        default:
          fail(loc, "only assignments, function definitions and imports are allowed at module level");
      }
    }
    for (auto& [n, v] : f.env)
      for (int e : v.el)
        if (!g_.is_const(e)) fail(loc, "module-level value '" + n + "' must be a constant");
    out = std::move(f.env);
    frame_ = nullptr;
  }

  int max_grasp = -1;

 private:
  Graph& g_;
  const Env& globals_;
  const Graph* globals_graph_;
  std::vector<CompileError>* warnings_;
  Frame* frame_ = nullptr;
  std::vector<const Stmt*> stack_;
  std::size_t steps_ = 0;
  std::set<int> warned_;

  void warn(const Stmt& s, const std::string& msg) {
    if (warnings_ && warned_.insert(s.line).second) warnings_->push_back({s.line, s.column, msg});
  }
};

}  // namespace

struct ModuleCompiler::Impl {
  const syntax::Module& m;
  int k;
  Loc loc;
  Graph graph;
  Env globals;
  int max_used = -1;
  Impl(const syntax::Module& mod, int kk) : m(mod), k(kk), graph(kk, &loc) {}
};

ModuleCompiler::ModuleCompiler(const syntax::Module& m, int num_keypoints)
    : impl_(std::make_unique<Impl>(m, num_keypoints)) {
  static const Env empty;
  Interp in(impl_->graph, empty, nullptr, nullptr);
  in.run_module(m, impl_->globals);
}

ModuleCompiler::~ModuleCompiler() = default;

int ModuleCompiler::max_keypoint_used() const { return impl_->max_used; }

}  // namespace compiler

// Turns the graph of one function into a compact tape: dead nodes dropped, constants and operations renumbered.
struct TapeBuilder {
  // max_row: highest keypoint row the tape reads (-1 when none)
  static Tape build(const compiler::Graph& g, int out, int k, int* max_row) {
    Tape t;
    t.k_ = k;
    const int nin = 3 + 3 * k;
    std::vector<char> live(g.nodes.size(), 0);
    live[static_cast<std::size_t>(out)] = 1;
    for (std::size_t i = g.nodes.size(); i-- > 0;) {
      if (!live[i]) continue;
      const compiler::BNode& n = g.nodes[i];
      if (n.op == compiler::kInput || n.op == compiler::kConst) continue;
      if (n.op == ops::Grasp) continue;
      live[static_cast<std::size_t>(n.a)] = 1;
      if (n.b >= 0) live[static_cast<std::size_t>(n.b)] = 1;
      if (n.c >= 0) live[static_cast<std::size_t>(n.c)] = 1;
    }
    std::vector<std::int32_t> slot(g.nodes.size(), -1);
    for (int i = 0; i < nin; ++i) slot[static_cast<std::size_t>(i)] = i;
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
      if (live[i] && g.nodes[i].op == compiler::kConst) {
        slot[i] = nin + static_cast<std::int32_t>(t.consts_.size());
        t.consts_.push_back(g.nodes[i].val);
      }
    const std::int32_t base = nin + static_cast<std::int32_t>(t.consts_.size());
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
      const compiler::BNode& n = g.nodes[i];
      if (!live[i]) continue;
      if (n.op == compiler::kInput) {
        (i < 3 ? t.dep_ee_ : t.dep_kp_) = true;
        if (i >= 3) *max_row = std::max(*max_row, static_cast<int>(i - 3) / 3);
        continue;
      }
      if (n.op == compiler::kConst) continue;
      slot[i] = base + static_cast<std::int32_t>(t.nodes_.size());
      TapeNode tn{n.op, 0, 0, 0};
      if (n.op == ops::Grasp) {
        tn.a = n.a;
        t.dep_grasp_ = true;
      } else {
        tn.a = slot[static_cast<std::size_t>(n.a)];
        tn.b = n.b >= 0 ? slot[static_cast<std::size_t>(n.b)] : tn.a;
        tn.c = n.c >= 0 ? slot[static_cast<std::size_t>(n.c)] : tn.a;
      }
      t.nodes_.push_back(tn);
    }
    t.out_ = slot[static_cast<std::size_t>(out)];
    return t;
  }
};

namespace compiler {

Tape ModuleCompiler::compile(const syntax::Stmt& def, std::vector<CompileError>& warnings) {
  Impl& im = *impl_;
  Graph g(im.k, &im.loc);
  Interp in(g, im.globals, &im.graph, &warnings);
  const Value r = in.run_constraint(def);
  in.loc = {def.line, def.column};
  if (r.k != VK::Arr)
    fail(in.loc, std::string("a constraint must return a number, but '") + def.name + "' returns " + kind_name(r));
  if (r.size() != 1)
    fail(in.loc, "a constraint must return a scalar cost, but '" + def.name + "' returns an array of shape " + shape_str(r.shape));
  int max_row = -1;
  Tape t = TapeBuilder::build(g, r.el[0], im.k, &max_row);
  im.max_used = std::max({im.max_used, in.max_grasp, max_row});
  return t;
}

}  // namespace compiler
}  // namespace rekep::lang
