// The interpreter's values (arrays from nested lists, iteration) and its elementwise operations: NumPy's
// broadcasting, Python's integer arithmetic on constants, comparisons, truth values and selects.
#include <algorithm>
#include <cmath>

#include "lang/compiler_interp.hpp"

namespace rekep::lang::compiler::detail {

using syntax::Comparison;
using syntax::Operator;

Value Interp::to_array(const Value& v) {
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
std::vector<int> Interp::broadcast_shape(const std::vector<int>& a, const std::vector<int>& b) {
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
std::vector<std::size_t> Interp::broadcast_index(const std::vector<int>& s, const std::vector<int>& out) {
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
Value Interp::map1(const Value& a, ops::Op o, DT dt) {
  Value r = arr(a.shape, {}, dt, false);
  for (int e : a.el) r.el.push_back(g_.op(o, e));
  return r;
}
Value Interp::numeric(const Value& v) {
  if (v.k == VK::List || v.k == VK::Tuple) return to_array(v);
  if (v.k != VK::Arr) fail(loc, std::string("expected a number or an array, got ") + kind_name(v));
  return v;
}

std::int64_t Interp::int_op(Operator op, std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  auto overflow = [&] { fail(loc, "integer overflow in constant arithmetic"); };
  switch (op) {
    case Operator::Add:
      if (__builtin_add_overflow(a, b, &r)) overflow();
      return r;
    case Operator::Sub:
      if (__builtin_sub_overflow(a, b, &r)) overflow();
      return r;
    case Operator::Mul:
      if (__builtin_mul_overflow(a, b, &r)) overflow();
      return r;
    case Operator::FloorDiv:
    case Operator::Mod: {
      if (b == 0) fail(loc, "integer division or modulo by zero");
      if (a == INT64_MIN && b == -1) overflow();
      std::int64_t q = a / b, m = a % b;
      if (m != 0 && ((m < 0) != (b < 0))) {
        --q;
        m += b;
      }
      return op == Operator::FloorDiv ? q : m;
    }
    case Operator::Pow: {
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

Value Interp::binop(Operator op, Value a, Value b) {
  if (op == Operator::Add && a.k == b.k && (a.k == VK::List || a.k == VK::Tuple)) {
    a.items.insert(a.items.end(), b.items.begin(), b.items.end());
    check_size(a.items.size());
    measure(a);
    return a;
  }
  if (op == Operator::Mul && (a.k == VK::List || a.k == VK::Tuple) && b.k == VK::Arr && b.py) {
    const std::int64_t n = const_int(b, "a list repetition count");
    Value r = a;
    r.items.clear();
    if (n > 0 && static_cast<std::size_t>(n) * a.items.size() > kMaxElements) check_size(kMaxElements + 1);
    if (n > 0) check_list(a.depth, static_cast<std::size_t>(n) * a.weight);
    for (std::int64_t i = 0; i < n; ++i) r.items.insert(r.items.end(), a.items.begin(), a.items.end());
    measure(r);
    return r;
  }
  if (a.k == VK::Str || b.k == VK::Str) fail(loc, "string arithmetic is not supported");
  if ((a.k == VK::List || a.k == VK::Tuple) && (b.k == VK::List || b.k == VK::Tuple))
    fail(loc, std::string("unsupported operand types for this operator: ") + kind_name(a) + " and " + kind_name(b));
  a = numeric(a);
  b = numeric(b);
  a.view = b.view = false;
  if (op == Operator::MatMul) return matmul(a, b, false);
  const DT dt = promote(promote(a.dt, b.dt), DT::Int);
  if (op == Operator::BitAnd || op == Operator::BitOr) {
    if (a.dt != DT::Bool || b.dt != DT::Bool) fail(loc, "& and | are supported on booleans only");
    return map2(a, b, DT::Bool, [&](int x, int y) { return g_.op(op == Operator::BitAnd ? ops::And : ops::Or, x, y); });
  }
  if (dt == DT::Int && op != Operator::Div && all_const(a) && all_const(b)) {
    if (op == Operator::Pow && b.py && a.py && g_.val(b.el[0]) < 0) {
      return map2(as_float(a), as_float(b), DT::Float, [&](int x, int y) { return g_.op(ops::Pow, x, y); });
    }
    return map2(a, b, DT::Int, [&](int x, int y) {
      return g_.constant(
          static_cast<double>(int_op(op, static_cast<std::int64_t>(g_.val(x)), static_cast<std::int64_t>(g_.val(y)))));
    });
  }
  ops::Op o;
  switch (op) {
    case Operator::Add: o = ops::Add; break;
    case Operator::Sub: o = ops::Sub; break;
    case Operator::Mul: o = ops::Mul; break;
    case Operator::Div: o = ops::Div; break;
    case Operator::FloorDiv: o = ops::FloorDiv; break;
    case Operator::Mod: o = ops::Mod; break;
    case Operator::Pow: o = ops::Pow; break;
    default: fail(loc, std::string("unsupported operator '") + syntax::text(op) + "'");
  }
  if ((op == Operator::Div || op == Operator::FloorDiv || op == Operator::Mod) && a.py && b.py &&
      g_.is_const(b.el[0]) && g_.val(b.el[0]) == 0)
    fail(loc, "division by zero");
  if (op == Operator::Pow)
    for (int e : b.el)
      if (g_.is_const(e) && std::fabs(g_.val(e)) > 1e6) fail(loc, "absurd exponent " + std::to_string(g_.val(e)));
  const DT out = (op == Operator::Div || dt == DT::Float) ? DT::Float : dt;
  return map2(a, b, out, [&](int x, int y) { return g_.op(o, x, y); });
}

Value Interp::compare(Comparison c, Value a, Value b) {
  if (c == Comparison::Is || c == Comparison::IsNot) {
    const bool same = (a.k == VK::None && b.k == VK::None);
    if (a.k != VK::None && b.k != VK::None) fail(loc, "'is' is supported only to compare with None");
    return cscalar((c == Comparison::Is) == same ? 1 : 0, DT::Bool, true);
  }
  if (c == Comparison::In || c == Comparison::NotIn) fail(loc, "'in' comparisons are not supported");
  a = numeric(a);
  b = numeric(b);
  static constexpr ops::Op kOps[] = {ops::Lt, ops::Le, ops::Gt, ops::Ge, ops::Eq, ops::Ne};  // as Comparison
  const ops::Op o = kOps[static_cast<std::size_t>(c)];
  return map2(a, b, DT::Bool, [&](int x, int y) { return g_.op(o, x, y); });
}

int Interp::truth(const Value& v) {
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

Value Interp::select(int c, const Value& a, const Value& b, const std::string& what) {
  if (g_.is_const(c)) return g_.val(c) != 0 ? a : b;
  if (a.k != b.k)
    fail(loc, what + " has different types on the two sides of an input-dependent condition (" + kind_name(a) + " vs " +
                  kind_name(b) + ")");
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

std::vector<Value> Interp::iterate(const Value& v) {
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
Value Interp::list_of(std::vector<Value> items, VK k) {
  check_size(items.size());
  Value r;
  r.k = k;
  r.items = std::move(items);
  measure(r);
  return r;
}

void Interp::measure(Value& list) {
  int depth = 1;
  std::size_t weight = list.items.size();
  for (const Value& v : list.items) {
    depth = std::max(depth, v.depth + 1);
    weight += v.weight;
  }
  check_list(depth, weight);
  list.depth = depth;
  list.weight = weight;
}

void Interp::check_list(int depth, std::size_t weight) {
  if (depth > kMaxListDepth)
    fail(loc, "lists nested too deeply: more than " + std::to_string(kMaxListDepth) + " levels");
  if (weight > kMaxListValues)
    fail(loc, "a list of more than " + std::to_string(kMaxListValues) + " values, nested lists included");
}

}  // namespace rekep::lang::compiler::detail
