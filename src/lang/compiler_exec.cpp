// Statements: assignment (names, unpacking, item assignment without aliasing), augmented assignment, `for`
// (unrolled), `if` (on constants, or a select between both branches), returns, helper calls (inlined), and the
// module level (imports, constants, defs).
#include <algorithm>
#include <cmath>

#include "lang/compiler_interp.hpp"

namespace rekep::lang::compiler::detail {

bool contains_jump(const std::vector<Stmt>& body, bool in_nested_loop) {
  for (const Stmt& s : body) {
    if (s.kind == St::Return) return true;
    if ((s.kind == St::Break || s.kind == St::Continue) && !in_nested_loop) return true;
    if (s.kind == St::If && (contains_jump(s.body, in_nested_loop) || contains_jump(s.orelse, in_nested_loop)))
      return true;
    if (s.kind == St::For && contains_jump(s.body, true)) return true;
  }
  return false;
}

void Interp::step() {
  if (++steps_ > kMaxSteps)
    fail(loc, "the program is too costly: more than " + std::to_string(kMaxSteps) + " statements and loop iterations");
}

void Interp::bind(const Expr& target, const Value& v) {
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
        fail(loc, (items.size() > target.kids.size() ? "too many values to unpack (expected "
                                                     : "not enough values to unpack (expected ") +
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
        fail(loc, "item assignment into '" + base.name +
                      "', a view of an input or of another array; assign into a copy (np.array(...) or .copy())");
      if (frame_->aliased.count(base.name))
        fail(loc, "item assignment into '" + base.name +
                      "', which is also bound to another name; assign into a copy (.copy())");
      if (dst.k == VK::List) {
        std::vector<IndexItem> items = index_items(target.kids[1]);
        if (items.size() != 1 || items[0].k != IndexItem::Int) fail(loc, "list indices must be integers");
        auto& d = frame_->env.find(base.name)->second;
        d.items[static_cast<std::size_t>(normalize(items[0].i, static_cast<int>(d.items.size()), 0, false))] = v;
        measure(d);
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
          fail(loc, "assigning float values into the integer array '" + base.name +
                        "' would truncate them; create it with floats (e.g. np.zeros(3) or 0.0 literals)");
        for (int& x : src.el) x = g_.constant(std::trunc(g_.val(x)));
      }
      const std::vector<int> bs = broadcast_shape(src.shape, shape);
      if (bs != shape)
        fail(loc,
             "could not broadcast input array from shape " + shape_str(src.shape) + " into shape " + shape_str(shape));
      const auto si = broadcast_index(src.shape, shape);
      for (std::size_t i = 0; i < pos.size(); ++i) d.el[pos[i]] = src.el[si[i]];
      return;
    }
    case Ex::Attr: fail(loc, "attribute assignment is not supported");
    default: fail(loc, "cannot assign to this expression");
  }
}

Flow Interp::exec_seq(const std::vector<const Stmt*>& seq) {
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
        if (++splits_ > kMaxSplits)
          fail(loc, "more than " + std::to_string(kMaxSplits) +
                        " input-dependent `if`s that return, one after another: each compiles the rest of the function "
                        "twice");
        std::vector<const Stmt*> rest(seq.begin() + static_cast<std::ptrdiff_t>(i + 1), seq.end());
        Value results[2];
        for (int b = 0; b < 2; ++b) {
          const std::vector<Stmt>& branch = b == 0 ? s.body : s.orelse;
          std::vector<const Stmt*> path;
          for (const Stmt& x : branch) path.push_back(&x);
          path.insert(path.end(), rest.begin(), rest.end());
          Frame saved = *frame_;
          const Flow fl = exec_seq(path);
          if (fl != Flow::Return)
            fail({s.line, s.column}, "every branch of an input-dependent `if` must end in a return");
          results[b] = frame_->ret;
          *frame_ = std::move(saved);
        }
        --splits_;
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
Flow Interp::exec_list(const std::vector<Stmt>& body) {
  std::vector<const Stmt*> seq;
  for (const Stmt& s : body) seq.push_back(&s);
  return exec_seq(seq);
}

Flow Interp::exec(const Stmt& s) {
  loc = {s.line, s.column};
  step();
  switch (s.kind) {
    case St::Expr:
      if (s.value.kind != Ex::Str) eval(s.value);
      return Flow::Normal;
    case St::Pass: return Flow::Normal;
    case St::Break: return Flow::Break;
    case St::Continue: return Flow::Continue;
    case St::Return: frame_->ret = s.has_value ? eval(s.value) : Value{}; return Flow::Return;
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
      if (t.kind != Ex::Name && t.kind != Ex::Subscript)
        fail(loc, "augmented assignment to this target is not supported");
      const Value cur = eval(t);
      if (t.kind == Ex::Name && cur.k == VK::Arr && !cur.py && (cur.view || frame_->aliased.count(t.name)))
        fail(loc,
             "in-place update of '" + t.name + "', a view of another array; use `" + t.name + " = " + t.name + " ...`");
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

Value Interp::call_function(const Stmt& def, std::vector<Value> args, const Kwargs& kw) {
  if (std::find(stack_.begin(), stack_.end(), &def) != stack_.end())
    fail(loc, "recursive call to '" + def.name + "' is not allowed");
  if (static_cast<int>(stack_.size()) >= kMaxCallDepth) fail(loc, "helper calls nested too deeply");
  const std::size_t np = def.params.size();
  if (args.size() > np)
    fail(loc, def.name + "() takes " + std::to_string(np) + " positional arguments but " + std::to_string(args.size()) +
                  " were given");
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

Value Interp::run_constraint(const Stmt& def) {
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

void Interp::run_module(const syntax::Module& m, Env& out) {
  Frame f;
  frame_ = &f;
  for (const Stmt& s : m.body) {
    loc = {s.line, s.column};
    switch (s.kind) {
      case St::Import:
      case St::Def:
      case St::Assign:
      case St::AugAssign:
      case St::Pass: exec(s); break;
      case St::Expr:
        if (s.value.kind != Ex::Str)
          fail(loc, "only assignments, function definitions and imports are allowed at module level");
        break;
      default: fail(loc, "only assignments, function definitions and imports are allowed at module level");
    }
  }
  for (auto& [n, v] : f.env)
    for (int e : v.el)
      if (!g_.is_const(e)) fail(loc, "module-level value '" + n + "' must be a constant");
  out = std::move(f.env);
  frame_ = nullptr;
}

void Interp::warn(const Stmt& s, const std::string& msg) {
  if (warnings_ && warned_.insert(s.line).second) warnings_->push_back({s.line, s.column, msg});
}

}  // namespace rekep::lang::compiler::detail
