// NumPy functions and Python built-ins: reductions, norms, products, stacking, elementwise functions, in one
// table per namespace (name, arity, keywords, handler) that the checker and the interpreter both read; array
// attributes and methods.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "lang/compiler_interp.hpp"

namespace rekep::lang::compiler::detail {

namespace {

// .<name> of an array that is a method (the rest are properties: T, shape, ndim, size)
constexpr const char* kArrayMethods[] = {"mean", "max", "min", "sum", "copy", "dot", "flatten"};
constexpr const char* kArrayProperties[] = {"T", "shape", "ndim", "size"};

void check_arity(const std::vector<Value>& a, std::size_t lo, std::size_t hi, const std::string& fn, const Loc& at) {
  if (a.size() < lo || a.size() > hi)
    fail(at, fn + "() takes " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)) +
                 " positional arguments but " + std::to_string(a.size()) + " were given");
}

const Function* find(const std::vector<Function>& table, std::string_view name) {
  for (const Function& f : table)
    if (name == f.name) return &f;
  return nullptr;
}

}  // namespace

const Function* numpy_function(std::string_view name) { return find(Interp::numpy_table(), name); }
const Function* builtin_function(std::string_view name) { return find(Interp::builtin_table(), name); }

bool is_numpy_name(std::string_view name) {
  return numpy_function(name) || name == "pi" || name == "e" || name == "inf" || name == "newaxis" || name == "linalg";
}

bool is_value_attribute(std::string_view name) {
  for (const char* m : kArrayMethods)
    if (name == m) return true;
  for (const char* p : kArrayProperties)
    if (name == p) return true;
  return name == "append";
}

Value Interp::reduction(const Call& c, Red r) {
  const Value x = numeric(c.args[0]);
  const Value* ax = c.args.size() == 2 ? &c.args[1] : kwarg(c.kw, "axis");
  return reduce(x, axis_arg(ax, x.shape.size()), r);
}

Value Interp::elementwise(const Call& c, ops::Op o) { return map1(as_float(numeric(c.args[0])), o); }

const std::vector<Function>& Interp::builtin_table() {
  using I = Interp;
  static const std::vector<Function> t{
      {"get_grasping_cost_by_keypoint_idx",
       1,
       1,
       {},
       [](I& in, const Call& c) {
         const std::int64_t i = in.const_int(c.args[0], "the keypoint index of get_grasping_cost_by_keypoint_idx");
         const int k = in.g_.num_keypoints();
         if (i < 0 || i >= k)
           fail(in.loc, "keypoint index " + std::to_string(i) + " is out of range: " + keypoint_range(k));
         in.max_grasp = std::max(in.max_grasp, static_cast<int>(i));
         return in.arr({}, {in.g_.op(ops::Grasp, static_cast<int>(i))}, DT::Int, true);
       }},
      {"abs",
       1,
       1,
       {},
       [](I& in, const Call& c) {
         const Value x = in.numeric(c.args[0]);
         Value r = in.map1(x, ops::Abs, x.dt);
         r.py = c.args[0].k == VK::Arr && c.args[0].py;
         return r;
       }},
      {"min", 0, Function::kAny, {}, [](I& in, const Call& c) { return in.py_minmax(c.args, false, c.fn); }},
      {"max", 0, Function::kAny, {}, [](I& in, const Call& c) { return in.py_minmax(c.args, true, c.fn); }},
      {"sum",
       1,
       2,
       {},
       [](I& in, const Call& c) {
         Value acc = c.args.size() == 2 ? c.args[1] : in.cscalar(0, DT::Int, true);
         for (const Value& x : in.iterate(c.args[0])) acc = in.binop(syntax::Operator::Add, acc, x);
         return acc;
       }},
      {"len",
       1,
       1,
       {},
       [](I& in, const Call& c) {
         const Value& x = c.args[0];
         if (x.k == VK::List || x.k == VK::Tuple) return in.cscalar(static_cast<double>(x.items.size()), DT::Int, true);
         if (x.k == VK::Arr && !x.shape.empty()) return in.cscalar(x.shape[0], DT::Int, true);
         fail(in.loc, std::string("object of type '") + kind_name(x) + "' has no len()");
       }},
      {"float", 1, 1, {}, [](I& in, const Call& c) { return in.arr({}, {in.scalar_of(c.args[0])}, DT::Float, true); }},
      {"bool",
       1,
       1,
       {},
       [](I& in, const Call& c) {
         const int e = in.scalar_of(c.args[0]);
         return in.arr({}, {in.truth(in.arr({}, {e}, DT::Float))}, DT::Bool, true);
       }},
      {"int",
       1,
       1,
       {},
       [](I& in, const Call& c) {
         const int e = in.scalar_of(c.args[0]);
         if (!in.g_.is_const(e)) fail(in.loc, "int() of a value computed from the inputs is not supported");
         const double v = std::trunc(in.g_.val(e));
         if (!std::isfinite(v) || std::fabs(v) > 9e15) fail(in.loc, "int() of a non-finite or huge value");
         return in.cscalar(v, DT::Int, true);
       }},
      {"pow", 2, 2, {}, [](I& in, const Call& c) { return in.binop(syntax::Operator::Pow, c.args[0], c.args[1]); }},
      {"range",
       1,
       3,
       {},
       [](I& in, const Call& c) {
         const auto& a = c.args;
         std::int64_t start = 0, stop, step = 1;
         if (a.size() == 1) {
           stop = in.const_int(a[0], "range()'s argument");
         } else {
           start = in.const_int(a[0], "range()'s start");
           stop = in.const_int(a[1], "range()'s stop");
           if (a.size() == 3) step = in.const_int(a[2], "range()'s step");
         }
         if (step == 0) fail(in.loc, "range() arg 3 must not be zero");
         std::vector<Value> items;
         for (std::int64_t i = start; step > 0 ? i < stop : i > stop; i += step) {
           if (items.size() >= kMaxElements) in.check_size(kMaxElements + 1);
           items.push_back(in.cscalar(static_cast<double>(i), DT::Int, true));
         }
         return in.list_of(std::move(items));
       }},
      {"zip",
       0,
       Function::kAny,
       {},
       [](I& in, const Call& c) {
         std::vector<std::vector<Value>> its;
         std::size_t n = SIZE_MAX;
         for (const Value& v : c.args) {
           its.push_back(in.iterate(v));
           n = std::min(n, its.back().size());
         }
         std::vector<Value> out;
         for (std::size_t i = 0; its.size() && i < n; ++i) {
           std::vector<Value> t;
           for (auto& it : its) t.push_back(it[i]);
           out.push_back(in.list_of(std::move(t), VK::Tuple));
         }
         return in.list_of(std::move(out));
       }},
      {"enumerate",
       1,
       2,
       {},
       [](I& in, const Call& c) {
         std::int64_t start = c.args.size() == 2 ? in.const_int(c.args[1], "enumerate()'s start") : 0;
         std::vector<Value> out;
         for (Value& v : in.iterate(c.args[0]))
           out.push_back(in.list_of({in.cscalar(static_cast<double>(start++), DT::Int, true), v}, VK::Tuple));
         return in.list_of(std::move(out));
       }},
      {"list",
       0,
       1,
       {},
       [](I& in, const Call& c) {
         return in.list_of(c.args.empty() ? std::vector<Value>{} : in.iterate(c.args[0]), VK::List);
       }},
      {"tuple",
       0,
       1,
       {},
       [](I& in, const Call& c) {
         return in.list_of(c.args.empty() ? std::vector<Value>{} : in.iterate(c.args[0]), VK::Tuple);
       }},
  };
  return t;
}

const std::vector<Function>& Interp::numpy_table() {
  using I = Interp;
  // np.maximum/minimum/arctan2: elementwise binary (float, or the operands' dtype), not Python scalars
  static constexpr auto binary = [](I& in, const Call& c, ops::Op o, bool to_float) {
    const Value x = in.numeric(c.args[0]), y = in.numeric(c.args[1]);
    const DT dt = to_float ? DT::Float : promote(x.dt, y.dt);
    Value r = in.map2(x, y, dt, [&](int p, int q) { return in.g_.op(o, p, q); });
    r.py = false;
    return r;
  };
  // np.abs/sign/square: elementwise unary keeping the dtype (square: at least int)
  static constexpr auto same_dtype = [](I& in, const Call& c, ops::Op o, DT at_least) {
    const Value x = in.numeric(c.args[0]);
    return in.map1(x, o, promote(x.dt, at_least));
  };
  // np.degrees/radians: times a constant factor
  static constexpr auto scaled = [](I& in, const Call& c, double f) {
    Value x = in.as_float(in.numeric(c.args[0]));
    Value r = in.arr(x.shape, {}, DT::Float);
    for (int e : x.el) r.el.push_back(in.g_.op(ops::Mul, e, in.g_.constant(f)));
    return r;
  };
  static const std::vector<Function> t{
      {"array", 1, 1, {"dtype"}, [](I& in, const Call& c) { return in.np_array(c, false); }},
      {"asarray", 1, 1, {"dtype"}, [](I& in, const Call& c) { return in.np_array(c, true); }},
      {"zeros", 1, 1, {"dtype"}, [](I& in, const Call& c) { return in.filled(c.args[0], 0.0); }},
      {"ones", 1, 1, {"dtype"}, [](I& in, const Call& c) { return in.filled(c.args[0], 1.0); }},
      {"float64",
       1,
       1,
       {},
       [](I& in, const Call& c) {
         Value r = in.as_float(in.numeric(c.args[0]));
         r.py = false;
         return r;
       }},
      {"linalg.norm",
       1,
       2,
       {"axis", "ord"},
       [](I& in, const Call& c) {
         const Value x = in.numeric(c.args[0]);
         const Value* ord = c.args.size() == 2 ? &c.args[1] : kwarg(c.kw, "ord");
         return in.norm(x, ord, in.axis_arg(kwarg(c.kw, "axis"), x.shape.size()));
       }},
      {"mean", 1, 2, {"axis"}, [](I& in, const Call& c) { return in.reduction(c, Red::Mean); }},
      {"sum", 1, 2, {"axis"}, [](I& in, const Call& c) { return in.reduction(c, Red::Sum); }},
      {"max", 1, 2, {"axis"}, [](I& in, const Call& c) { return in.reduction(c, Red::Max); }},
      {"amax", 1, 2, {"axis"}, [](I& in, const Call& c) { return in.reduction(c, Red::Max); }},
      {"min", 1, 2, {"axis"}, [](I& in, const Call& c) { return in.reduction(c, Red::Min); }},
      {"amin", 1, 2, {"axis"}, [](I& in, const Call& c) { return in.reduction(c, Red::Min); }},
      {"dot", 2, 2, {}, [](I& in, const Call& c) { return in.matmul(c.args[0], c.args[1], true); }},
      {"matmul", 2, 2, {}, [](I& in, const Call& c) { return in.matmul(c.args[0], c.args[1], false); }},
      {"cross", 2, 2, {}, [](I& in, const Call& c) { return in.cross(c.args[0], c.args[1]); }},
      {"maximum", 2, 2, {}, [](I& in, const Call& c) { return binary(in, c, ops::Maximum, false); }},
      {"minimum", 2, 2, {}, [](I& in, const Call& c) { return binary(in, c, ops::Minimum, false); }},
      {"arctan2", 2, 2, {}, [](I& in, const Call& c) { return binary(in, c, ops::Atan2, true); }},
      {"clip",
       3,
       3,
       {},
       [](I& in, const Call& c) {
         const Value x = in.numeric(c.args[0]), lo = in.numeric(c.args[1]), hi = in.numeric(c.args[2]);
         Value m = in.map2(x, lo, DT::Float, [&](int p, int q) { return in.g_.op(ops::Maximum, p, q); });
         Value r = in.map2(m, hi, DT::Float, [&](int p, int q) { return in.g_.op(ops::Minimum, p, q); });
         r.dt = promote(promote(x.dt, lo.dt), hi.dt);
         r.py = false;
         return r;
       }},
      {"abs", 1, 1, {}, [](I& in, const Call& c) { return same_dtype(in, c, ops::Abs, DT::Bool); }},
      {"absolute", 1, 1, {}, [](I& in, const Call& c) { return same_dtype(in, c, ops::Abs, DT::Bool); }},
      {"sign", 1, 1, {}, [](I& in, const Call& c) { return same_dtype(in, c, ops::Sign, DT::Bool); }},
      {"square", 1, 1, {}, [](I& in, const Call& c) { return same_dtype(in, c, ops::Square, DT::Int); }},
      {"sqrt", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Sqrt); }},
      {"sin", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Sin); }},
      {"cos", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Cos); }},
      {"tan", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Tan); }},
      {"arcsin", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Asin); }},
      {"arccos", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Acos); }},
      {"arctan", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Atan); }},
      {"exp", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Exp); }},
      {"log", 1, 1, {}, [](I& in, const Call& c) { return in.elementwise(c, ops::Log); }},
      {"degrees", 1, 1, {}, [](I& in, const Call& c) { return scaled(in, c, 180.0 / M_PI); }},
      {"rad2deg", 1, 1, {}, [](I& in, const Call& c) { return scaled(in, c, 180.0 / M_PI); }},
      {"radians", 1, 1, {}, [](I& in, const Call& c) { return scaled(in, c, M_PI / 180.0); }},
      {"deg2rad", 1, 1, {}, [](I& in, const Call& c) { return scaled(in, c, M_PI / 180.0); }},
      {"stack", 1, 1, {}, [](I& in, const Call& c) { return in.stack(c.args[0], 0); }},
      {"vstack", 1, 1, {}, [](I& in, const Call& c) { return in.stack(c.args[0], 1); }},
      {"hstack", 1, 1, {}, [](I& in, const Call& c) { return in.stack(c.args[0], 2); }},
      {"concatenate", 1, 1, {}, [](I& in, const Call& c) { return in.stack(c.args[0], 2); }},
  };
  return t;
}

Value Interp::np_array(const Call& c, bool as_view) {
  Value r = to_array(c.args[0]);
  r.py = false;
  r.view = as_view && c.args[0].k == VK::Arr && c.args[0].view;
  if (const Value* d = kwarg(c.kw, "dtype")) {
    if (d->k == VK::Builtin && (d->name == "float" || d->name == "np.float64"))
      r.dt = DT::Float;
    else
      fail(loc, "only dtype=float / np.float64 is supported");
  }
  return r;
}

int Interp::scalar_of(const Value& v) {
  const Value x = numeric(v);
  if (x.size() != 1) fail(loc, "only arrays of one element can be converted to Python scalars");
  return x.el[0];
}

Value Interp::call_builtin(const std::string& fn, std::vector<Value> a, const Kwargs& kw) {
  const bool np = fn.rfind("np.", 0) == 0;
  const Function* f = np ? numpy_function(std::string_view(fn).substr(3)) : builtin_function(fn);
  if (!f) fail(loc, "'" + fn + "' is not supported");
  for (const auto& arg : kw) {
    const std::string& k = arg.first;
    if (std::find_if(f->keywords.begin(), f->keywords.end(), [&](const char* w) { return w && k == w; }) ==
        f->keywords.end())
      fail(loc, fn + "() got an unsupported keyword argument '" + k + "'");
  }
  check_arity(a, f->min_args, f->max_args, fn, loc);
  return f->handler(*this, Call{fn, a, kw});
}

std::optional<int> Interp::axis_arg(const Value* v, std::size_t ndim) {
  if (!v || v->k == VK::None) return std::nullopt;
  std::int64_t a = const_int(*v, "axis");
  const auto n = static_cast<std::int64_t>(ndim);
  if (a < -n || a >= n)
    fail(loc, "axis " + std::to_string(a) + " is out of bounds for array of dimension " + std::to_string(ndim));
  return static_cast<int>(a < 0 ? a + n : a);
}
Value Interp::reduce(Value x, std::optional<int> axis, Red r) {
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
Value Interp::norm(Value x, const Value* ord, std::optional<int> axis) {
  x = as_float(numeric(x));
  int o = 2;  // 2 (Euclidean / Frobenius), 1, or 0 for inf
  if (ord && ord->k != VK::None) {
    const Value a = numeric(*ord);
    if (!a.scalar() || !g_.is_const(a.el[0])) fail(loc, "ord must be a constant");
    const double v = g_.val(a.el[0]);
    if (v == 1)
      o = 1;
    else if (v == std::numeric_limits<double>::infinity())
      o = 0;
    else if (v != 2)
      fail(loc, "np.linalg.norm: only ord=None, 1, 2 and np.inf are supported");
    if (x.shape.size() != 1 && !axis) fail(loc, "np.linalg.norm: ord is supported for vectors only");
  }
  if (o == 2) {
    Value sq = map1(x, ops::Square);
    return map1(reduce(sq, axis, Red::Sum), ops::Sqrt);
  }
  Value a = map1(x, ops::Abs);
  return reduce(a, axis, o == 1 ? Red::Sum : Red::Max);
}
int Interp::dot_elems(const std::vector<int>& a, const std::vector<int>& b) {
  int acc = g_.op(ops::Mul, a[0], b[0]);
  for (std::size_t i = 1; i < a.size(); ++i) acc = g_.op(ops::Add, acc, g_.op(ops::Mul, a[i], b[i]));
  return acc;
}
Value Interp::matmul(Value a, Value b, bool allow_scalars) {
  a = numeric(a);
  b = numeric(b);
  const DT dt = promote(promote(a.dt, b.dt), DT::Int);
  if (a.shape.empty() || b.shape.empty()) {
    if (!allow_scalars) fail(loc, "matmul: input operand does not have enough dimensions (use * for scalars)");
    return map2(a, b, dt, [&](int x, int y) { return g_.op(ops::Mul, x, y); });
  }
  if (a.shape.size() > 2 || b.shape.size() > 2)
    fail(loc, "dot/matmul of arrays with more than 2 dimensions is not supported");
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
Value Interp::cross(Value a, Value b) {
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
    auto A = [&](int i) {
      return i < na ? a.el[ia[f] * static_cast<std::size_t>(na) + static_cast<std::size_t>(i)] : zero;
    };
    auto B = [&](int i) {
      return i < nb ? b.el[ib[f] * static_cast<std::size_t>(nb) + static_cast<std::size_t>(i)] : zero;
    };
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
Value Interp::stack(const Value& seq, int mode) {  // 0 stack(axis 0), 1 vstack, 2 hstack / concatenate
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
Value Interp::filled(const Value& shape_v, double fill) {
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

const Value* Interp::kwarg(const Kwargs& kw, const std::string& name) {
  for (const auto& [k, v] : kw)
    if (k == name) return &v;
  return nullptr;
}
Value Interp::py_minmax(const std::vector<Value>& args, bool is_max, const std::string& fn) {
  if (args.empty()) fail(loc, fn + " expected at least 1 argument, got 0");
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

Value Interp::call_method(const Value& m, std::vector<Value> a, const Kwargs& kw) {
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
    check_arity(a, 1, 1, "dot", loc);
    return matmul(self, a[0], true);
  }
  std::vector<Value> args{self};
  args.insert(args.end(), a.begin(), a.end());
  return call_builtin("np." + n, std::move(args), kw);
}

Value Interp::attribute(const Value& base, const std::string& attr) {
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
      if (numpy_function(attr)) {
        Value r;
        r.k = VK::Builtin;
        r.name = "np." + attr;
        return r;
      }
    } else if (numpy_function("linalg." + attr)) {
      Value r;
      r.k = VK::Builtin;
      r.name = "np.linalg." + attr;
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
    if (std::find(std::begin(kArrayMethods), std::end(kArrayMethods), attr) != std::end(kArrayMethods)) {
      Value m;
      m.k = VK::Method;
      m.name = attr;
      m.items.push_back(base);
      return m;
    }
  }
  fail(loc, std::string("'") + kind_name(base) + "' has no supported attribute '" + attr + "'");
}

}  // namespace rekep::lang::compiler::detail
