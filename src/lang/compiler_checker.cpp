// Static checks of a parsed module: imports, dunders, forbidden built-ins (I/O, reflection, dynamic code),
// unsupported attributes, statements and operators, and recursion among the module's functions.
#include <map>
#include <set>

#include "lang/compiler_interp.hpp"

namespace rekep::lang::compiler {

using namespace detail;
using syntax::Operator;

namespace {

const std::set<std::string>& forbidden_calls() {
  static const std::set<std::string> s{
      "exec", "eval",   "open",       "getattr",     "setattr",      "delattr",  "compile", "globals", "locals",
      "vars", "input",  "breakpoint", "exit",        "quit",         "help",     "dir",     "print",   "memoryview",
      "type", "object", "super",      "classmethod", "staticmethod", "property", "id",      "hash"};
  return s;
}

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
    if (line >= 1 && static_cast<std::size_t>(line) <= m_.lines.size())
      d.source_line = m_.lines[static_cast<std::size_t>(line - 1)];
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
        if (!fn.empty() && defs_.count(s.name))
          report(fn, s.line, s.column, "nested function shadows '" + s.name + "'");
        for (const std::string& p : s.params) name_check(s.name, p, s.line, s.column);
        for (const Expr& d : s.defaults) expr(d, fn);
        for (const Stmt& b : s.body) stmt(b, fn.empty() ? s.name : fn);
        return;
      default: break;
    }
    for (const Expr& t : s.targets) expr(t, fn);
    if (s.kind != St::Import && s.kind != St::Other) expr(s.value, fn);
    for (const Stmt& b : s.body) stmt(b, fn);
    for (const Stmt& b : s.orelse) stmt(b, fn);
  }

  // Every node of `root`, in the order of a pre-order walk, with an explicit stack: a chain of 100 000
  // operators does not recurse.
  void expr(const Expr& root, const std::string& fn) {
    struct Item {
      const Expr* e;
      const std::string* keyword;  // the keyword whose value e is, if any
    };
    std::vector<Item> todo{{&root, nullptr}};
    while (!todo.empty()) {
      const Item it = todo.back();
      todo.pop_back();
      if (it.keyword) name_check(fn, *it.keyword, it.e->line, it.e->column);
      if (node(*it.e, fn)) continue;
      const Expr& e = *it.e;
      for (auto c = e.comps.rbegin(); c != e.comps.rend(); ++c) {
        for (auto i = c->ifs.rbegin(); i != c->ifs.rend(); ++i) todo.push_back({&*i, nullptr});
        todo.push_back({&c->iter, nullptr});
        todo.push_back({&c->target, nullptr});
      }
      for (auto k = e.kw.rbegin(); k != e.kw.rend(); ++k) todo.push_back({&k->value, &k->name});
      for (auto k = e.kids.rbegin(); k != e.kids.rend(); ++k) todo.push_back({&*k, nullptr});
    }
  }

  // The checks of one node; true when its children are not to be checked.
  bool node(const Expr& e, const std::string& fn) {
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
          if (!is_numpy_name(e.name))
            report(fn, e.line, e.column, "'" + base.name + "." + e.name + "' is not in the supported NumPy subset");
        } else if (base.kind == Ex::Attr && base.name == "linalg") {
          if (!numpy_function("linalg." + e.name))
            report(fn, e.line, e.column, "'linalg." + e.name + "' is not supported (only linalg.norm)");
        } else if (!is_value_attribute(e.name)) {
          report(fn, e.line, e.column, "attribute '" + e.name + "' is not supported");
        }
        break;
      }
      case Ex::Call:
        if (e.kids[0].kind == Ex::Name && !fn.empty()) calls_[fn].emplace_back(e.kids[0].name, Loc{e.line, e.column});
        break;
      case Ex::Lambda: report(fn, e.line, e.column, "lambda is not supported; define a helper function"); return true;
      case Ex::Dict: report(fn, e.line, e.column, "dict and set literals are not supported"); return true;
      case Ex::Star: report(fn, e.line, e.column, "starred expressions are not supported"); break;
      case Ex::Bin:
        if (e.op == Operator::LShift || e.op == Operator::RShift || e.op == Operator::BitXor)
          report(fn, e.line, e.column, "bitwise shift/xor operators are not supported");
        break;
      default: break;
    }
    return false;
  }

  void recursion() {
    // depth-first search for a cycle among module functions, with an explicit stack (a chain of 30 000
    // helpers does not recurse); report the call that closes it
    std::map<std::string, int> state;  // 0 new, 1 on stack, 2 done
    for (const std::string& root : defs_) {
      if (state[root] != 0) continue;
      std::vector<std::pair<std::string, std::size_t>> path{{root, 0}};  // function, next call to follow
      state[root] = 1;
      while (!path.empty()) {
        auto& [f, next] = path.back();
        const auto& calls = calls_[f];
        if (next == calls.size()) {
          state[f] = 2;
          path.pop_back();
          continue;
        }
        const auto& [callee, at] = calls[next++];
        if (!defs_.count(callee)) continue;
        if (state[callee] == 1) {
          report(f, at.line, at.column, "recursive call to '" + callee + "' is not allowed");
        } else if (state[callee] == 0) {
          state[callee] = 1;
          path.emplace_back(callee, 0);  // invalidates f and next, which are not used again
        }
      }
    }
  }
};

}  // namespace

std::vector<Diagnostic> static_check(const syntax::Module& m, const std::string& file) {
  return Checker(m, file).run();
}

}  // namespace rekep::lang::compiler
