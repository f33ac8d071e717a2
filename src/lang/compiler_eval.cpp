// Expressions: names, literals, operators, subscripts, attributes, calls, comprehensions and conditional
// expressions, evaluated on symbolic values.
#include <algorithm>

#include "lang/compiler_interp.hpp"

namespace rekep::lang::compiler::detail {

using syntax::Operator;

Value Interp::lookup(const std::string& n, const Expr& e) {
  if (frame_) {
    auto it = frame_->env.find(n);
    if (it != frame_->env.end()) return it->second;
  }
  auto it = globals_.find(n);
  if (it != globals_.end()) return import_global(it->second);
  if (builtin_function(n)) {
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
Value Interp::import_global(Value v) {
  if (!globals_graph_ || globals_graph_ == &g_) return v;
  for (int& e : v.el) e = g_.constant(globals_graph_->val(e));
  for (Value& it : v.items) it = import_global(it);
  return v;
}

Value Interp::eval(const Expr& e) {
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
    case Ex::Attr:
    case Ex::Subscript:
    case Ex::Bin: return eval_chain(e);
    case Ex::Call: return chain_link(e) ? eval_chain(e) : call(e);
    case Ex::Unary: {
      Value x = eval(e.kids[0]);
      loc = {e.line, e.column};
      if (e.op == Operator::Not) {
        const int t = truth(x);
        return arr({}, {g_.op(ops::Not, t)}, DT::Bool, true);
      }
      if (e.op == Operator::Invert) fail(loc, "the ~ operator is not supported");
      x = numeric(x);
      if (e.op == Operator::Pos) return x;
      if (x.dt != DT::Float && all_const(x)) return binop(Operator::Sub, cscalar(0, DT::Int, x.py), x);
      Value r = map1(x, ops::Neg, promote(x.dt, DT::Int));
      r.py = x.py;
      return r;
    }
    case Ex::Compare: {
      Value left = eval(e.kids[0]);
      Value acc;
      for (std::size_t i = 0; i < e.cmp.size(); ++i) {
        Value right = eval(e.kids[i + 1]);
        loc = {e.line, e.column};
        Value c = compare(e.cmp[i], left, right);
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
          const bool keep = (e.op == Operator::And) ? g_.val(t) == 0 : g_.val(t) != 0;
          if (keep) return acc;
          acc = eval(e.kids[i]);
          continue;
        }
        Value b = eval(e.kids[i]);
        loc = {e.line, e.column};
        acc = e.op == Operator::And ? select(t, numeric(b), numeric(acc), "the result of `and`")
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

void Interp::comprehension(const Expr& e, std::size_t level, std::vector<Value>& out) {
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
      if (!g_.is_const(t))
        fail(loc, "a comprehension filter on input-dependent values gives a length unknown at compile time");
      keep &= g_.val(t) != 0;
    }
    if (keep) comprehension(e, level + 1, out);
  }
}

bool Interp::list_append(const Expr& e) const {
  if (e.kind != Ex::Call) return false;
  const Expr& callee = e.kids[0];
  if (callee.kind != Ex::Attr || callee.name != "append" || callee.kids[0].kind != Ex::Name || !frame_) return false;
  auto it = frame_->env.find(callee.kids[0].name);
  return it != frame_->env.end() && it->second.k == VK::List;
}

bool Interp::chain_link(const Expr& e) const {
  return e.kind == Ex::Bin || e.kind == Ex::Subscript || e.kind == Ex::Attr || (e.kind == Ex::Call && !list_append(e));
}

Value Interp::eval_chain(const Expr& top) {
  std::vector<const Expr*> links;
  const Expr* e = &top;
  for (; chain_link(*e); e = &e->kids[0]) links.push_back(e);
  Value acc = eval(*e);
  for (auto it = links.rbegin(); it != links.rend(); ++it) {
    const Expr& link = **it;
    switch (link.kind) {
      case Ex::Bin: {
        Value b = eval(link.kids[1]);
        loc = {link.line, link.column};
        acc = binop(link.op, std::move(acc), std::move(b));
        break;
      }
      case Ex::Subscript:
        loc = {link.line, link.column};
        acc = subscript(acc, link.kids[1]);
        break;
      case Ex::Attr:
        loc = {link.line, link.column};
        acc = attribute(acc, link.name);
        break;
      default: acc = call_value(link, std::move(acc)); break;
    }
  }
  return acc;
}

Value Interp::call(const Expr& e) {
  if (!list_append(e)) return call_value(e, eval(e.kids[0]));
  // list.append mutates the local list in place
  const std::string& list = e.kids[0].kids[0].name;
  if (e.kids.size() != 2 || !e.kw.empty()) fail({e.line, e.column}, "append() takes exactly one argument");
  Value v = eval(e.kids[1]);
  auto it = frame_->env.find(list);
  loc = {e.line, e.column};
  check_size(it->second.items.size() + 1);
  check_list(v.depth + 1, it->second.weight + 1 + v.weight);
  it->second.items.push_back(std::move(v));
  measure(it->second);
  return Value{};
}

Value Interp::call_value(const Expr& e, Value f) {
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

}  // namespace rekep::lang::compiler::detail
