// The recursive-descent parser of the subset (tokens from syntax_lexer.cpp), and the syntax tree's own
// functions. No Debian library parses Python source into a tree we could use without linking CPython, so this
// is ours. ~750 lines: one class whose productions call one another, kept whole to be read as the grammar.
#include "lang/syntax.hpp"

#include <set>

#include "lang/syntax_lexer.hpp"

namespace rekep::lang::syntax {

namespace {

using detail::fail;
using detail::Tk;
using detail::Token;

const std::set<std::string>& keywords() {
  static const std::set<std::string> k{"False",  "None",   "True",    "and",      "as",       "assert", "async",
                                       "await",  "break",  "class",   "continue", "def",      "del",    "elif",
                                       "else",   "except", "finally", "for",      "from",     "global", "if",
                                       "import", "in",     "is",      "lambda",   "nonlocal", "not",    "or",
                                       "pass",   "raise",  "return",  "try",      "while",    "with",   "yield"};
  return k;
}

class Parser {
 public:
  explicit Parser(std::vector<Token> t) : t_(std::move(t)) {}

  std::vector<Stmt> module() {
    std::vector<Stmt> body;
    while (!at(Tk::End)) {
      if (at(Tk::Newline)) {
        ++i_;
        continue;
      }
      if (at(Tk::Indent)) fail(cur().line, cur().column, "unexpected indent");
      statement(body);
    }
    return body;
  }

 private:
  std::vector<Token> t_;
  std::size_t i_ = 0;
  int nesting_ = 0;

  // One level of nesting while alive; past `limit` levels the parse fails at the current token. Every
  // production that recurses goes through one, so the parser's depth (and the tree's, but for the left-deep
  // chains of binary operators and postfix operations, which every pass walks in a loop) is bounded.
  struct Nest {
    explicit Nest(int& c) : n(c) {}
    Nest(const Nest&) = delete;
    ~Nest() { --n; }
    int& n;
  };
  [[nodiscard]] Nest nest(int limit, const char* message) {
    if (++nesting_ > limit) error_here(message);
    return Nest{nesting_};
  }
  [[nodiscard]] Nest nest_expression() { return nest(kMaxExpressionNesting, "expression nested too deeply"); }

  const Token& cur() const { return t_[i_]; }
  bool at(Tk k) const { return cur().kind == k; }
  bool at_op(std::string_view o) const { return cur().kind == Tk::Op && cur().text == o; }
  bool at_kw(std::string_view k) const { return cur().kind == Tk::Name && cur().text == k; }
  [[noreturn]] void error_here(const std::string& msg) const {
    const Token& t = cur();
    std::string what = t.kind == Tk::Newline  ? "end of line"
                       : t.kind == Tk::End    ? "end of code"
                       : t.kind == Tk::Indent ? "indent"
                       : t.kind == Tk::Dedent ? "dedent"
                                              : "'" + t.text + "'";
    fail(t.line, t.column, msg + " (found " + what + ")");
  }
  void expect_op(std::string_view o) {
    if (!at_op(o)) error_here("expected '" + std::string(o) + "'");
    ++i_;
  }
  std::string expect_name() {
    if (!at(Tk::Name) || keywords().count(cur().text)) error_here("expected a name");
    return t_[i_++].text;
  }
  void end_of_simple() {
    if (at_op(";")) {
      ++i_;
      return;
    }
    if (!at(Tk::Newline) && !at(Tk::End)) error_here("expected end of statement");
    if (at(Tk::Newline)) ++i_;
  }

  Stmt make(St k) {
    Stmt s;
    s.kind = k;
    s.line = cur().line;
    s.column = cur().column;
    return s;
  }

  std::vector<Stmt> suite() {
    expect_op(":");
    std::vector<Stmt> body;
    if (!at(Tk::Newline)) {  // simple statements on the same line
      simple_statements(body);
      return body;
    }
    ++i_;
    while (at(Tk::Newline)) ++i_;
    if (!at(Tk::Indent)) error_here("expected an indented block");
    ++i_;
    const Nest block = nest(kMaxBlockNesting, "blocks nested too deeply");
    while (!at(Tk::Dedent) && !at(Tk::End)) {
      if (at(Tk::Newline)) {
        ++i_;
        continue;
      }
      statement(body);
    }
    if (at(Tk::Dedent)) ++i_;
    return body;
  }

  void simple_statements(std::vector<Stmt>& out) {
    while (true) {
      out.push_back(simple());
      if (at_op(";")) {
        ++i_;
        if (at(Tk::Newline) || at(Tk::End)) break;
        continue;
      }
      break;
    }
    if (!at(Tk::Newline) && !at(Tk::End)) error_here("expected end of statement");
    if (at(Tk::Newline)) ++i_;
  }

  void statement(std::vector<Stmt>& out) {
    if (at_kw("def")) return out.push_back(def());
    if (at_kw("if")) return out.push_back(if_stmt());
    if (at_kw("for")) {
      Stmt s = make(St::For);
      ++i_;
      s.targets.push_back(target_list());
      if (!at_kw("in")) error_here("expected 'in'");
      ++i_;
      s.value = testlist();
      s.body = suite();
      if (at_kw("else")) {
        Stmt o = make(St::Other);
        o.name = "for-else";
        ++i_;
        o.body = suite();
        s.orelse.push_back(std::move(o));
      }
      s.end_line = t_[i_ - 1].line;
      return out.push_back(std::move(s));
    }
    if (at_kw("while") || at_kw("class") || at_kw("try") || at_kw("with") || at_kw("async")) {
      Stmt s = make(St::Other);
      s.name = cur().text;
      // skip the header up to its ':' at bracket depth 0, then the block
      int depth = 0;
      while (!at(Tk::End) && !(depth == 0 && at_op(":"))) {
        if (at_op("(") || at_op("[") || at_op("{")) ++depth;
        if (at_op(")") || at_op("]") || at_op("}")) --depth;
        ++i_;
      }
      s.body = suite();
      while (at_kw("except") || at_kw("finally") || at_kw("else") || at_kw("elif")) {
        while (!at(Tk::End) && !at_op(":")) ++i_;
        suite();
      }
      return out.push_back(std::move(s));
    }
    simple_statements(out);
  }

  Stmt def() {
    Stmt s = make(St::Def);
    ++i_;
    s.name = expect_name();
    expect_op("(");
    while (!at_op(")")) {
      if (at_op("*") || at_op("**")) error_here("*args and **kwargs are not supported");
      s.params.push_back(expect_name());
      if (at_op(":")) {  // annotation
        ++i_;
        test();
      }
      if (at_op("=")) {
        ++i_;
        s.defaults.push_back(test());
        ++s.num_defaults;
      } else if (s.num_defaults > 0) {
        error_here("parameter without a default follows parameter with a default");
      }
      if (!at_op(",")) break;
      ++i_;
    }
    expect_op(")");
    if (at_op("->")) {
      ++i_;
      test();
    }
    s.body = suite();
    s.end_line = t_[i_ - 1].line;
    return s;
  }

  Stmt if_stmt() {
    Stmt s = make(St::If);
    ++i_;  // 'if' or 'elif'
    s.value = test();
    s.body = suite();
    if (at_kw("elif")) {
      const Nest chain = nest(kMaxBlockNesting, "blocks nested too deeply");  // an elif nests one level
      s.orelse.push_back(if_stmt());
    } else if (at_kw("else")) {
      ++i_;
      s.orelse = suite();
    }
    return s;
  }

  Stmt simple() {
    if (at_kw("return")) {
      Stmt s = make(St::Return);
      ++i_;
      if (!at(Tk::Newline) && !at(Tk::End) && !at_op(";")) {
        s.value = testlist();
        s.has_value = true;
      }
      return s;
    }
    if (at_kw("pass")) return (++i_, make_prev(St::Pass));
    if (at_kw("break")) return (++i_, make_prev(St::Break));
    if (at_kw("continue")) return (++i_, make_prev(St::Continue));
    if (at_kw("import")) {
      Stmt s = make(St::Import);
      ++i_;
      s.name = dotted();
      if (at_kw("as")) {
        ++i_;
        s.alias = expect_name();
      }
      if (at_op(",")) error_here("import one module a line");
      return s;
    }
    if (at_kw("from") || at_kw("global") || at_kw("nonlocal") || at_kw("del") || at_kw("assert") || at_kw("raise") ||
        at_kw("yield")) {
      Stmt s = make(St::Other);
      s.name = cur().text;
      if (s.name == "from") {
        ++i_;
        s.alias = dotted();
      }
      while (!at(Tk::Newline) && !at(Tk::End) && !at_op(";")) ++i_;
      return s;
    }
    Stmt s = make(St::Expr);
    Expr first = testlist(true);
    if (at_op("=")) {
      s.kind = St::Assign;
      std::vector<Expr> chain;
      chain.push_back(std::move(first));
      while (at_op("=")) {
        ++i_;
        chain.push_back(testlist(true));
      }
      s.value = std::move(chain.back());
      chain.pop_back();
      s.targets = std::move(chain);
      return s;
    }
    static const std::set<std::string> aug{
        "+=", "-=", "*=", "/=", "//=", "%=", "**=", "@=", "&=", "|=", "^=", ">>=", "<<="};
    if (cur().kind == Tk::Op && aug.count(cur().text)) {
      s.kind = St::AugAssign;
      const std::string o = cur().text.substr(0, cur().text.size() - 1);
      s.op = binary(o);
      ++i_;
      s.targets.push_back(std::move(first));
      s.value = testlist();
      return s;
    }
    if (at_op(":")) error_here("annotated assignments are not supported");
    s.value = std::move(first);
    return s;
  }
  Stmt make_prev(St k) {
    Stmt s;
    s.kind = k;
    s.line = t_[i_ - 1].line;
    s.column = t_[i_ - 1].column;
    return s;
  }

  std::string dotted() {
    std::string n = expect_name();
    while (at_op(".")) {
      ++i_;
      n += "." + expect_name();
    }
    return n;
  }

  // The binary operator written `o` ("+", "//", "**", ...).
  static Operator binary(std::string_view o) {
    for (Operator b :
         {Operator::Add, Operator::Sub, Operator::Mul, Operator::Div, Operator::FloorDiv, Operator::Mod, Operator::Pow,
          Operator::MatMul, Operator::BitAnd, Operator::BitOr, Operator::BitXor, Operator::LShift, Operator::RShift})
      if (o == text(b)) return b;
    return Operator::None;
  }

  Expr node(Ex k, const Token& at_tok) {
    Expr e;
    e.kind = k;
    e.line = at_tok.line;
    e.column = at_tok.column;
    return e;
  }

  // testlist: test (',' test)* [','] -> a Tuple when there is a comma
  Expr testlist(bool allow_star = false) {
    const Token start = cur();
    Expr first = allow_star && at_op("*") ? star() : test();
    if (!at_op(",")) return first;
    Expr tup = node(Ex::Tuple, start);
    tup.kids.push_back(std::move(first));
    while (at_op(",")) {
      ++i_;
      if (at(Tk::Newline) || at(Tk::End) || at_op("=") || at_op(")") || at_op(";")) break;
      tup.kids.push_back(allow_star && at_op("*") ? star() : test());
    }
    return tup;
  }
  Expr star() {
    Expr e = node(Ex::Star, cur());
    ++i_;
    e.kids.push_back(bitor_());
    return e;
  }
  // targets of `for`: exprlist (no conditional expressions, stops before 'in')
  Expr target_list() {
    const Token start = cur();
    Expr first = bitor_();
    if (!at_op(",")) return first;
    Expr tup = node(Ex::Tuple, start);
    tup.kids.push_back(std::move(first));
    while (at_op(",")) {
      ++i_;
      if (at_kw("in")) break;
      tup.kids.push_back(bitor_());
    }
    return tup;
  }

  Expr test() {
    if (at_kw("lambda")) {
      Expr e = node(Ex::Lambda, cur());
      while (!at_op(":") && !at(Tk::End)) ++i_;
      if (at_op(":")) ++i_;
      const Nest body = nest_expression();
      e.kids.push_back(test());
      return e;
    }
    const Token start = cur();
    Expr body = or_test();
    if (!at_kw("if")) return body;
    ++i_;
    Expr e = node(Ex::IfExp, start);
    Expr cond = or_test();
    if (!at_kw("else")) error_here("expected 'else' in conditional expression");
    ++i_;
    e.kids.push_back(std::move(body));
    e.kids.push_back(std::move(cond));
    const Nest orelse = nest_expression();
    e.kids.push_back(test());
    return e;
  }
  Expr or_test() {
    return bool_chain("or", Operator::Or, [this] { return and_test(); });
  }
  Expr and_test() {
    return bool_chain("and", Operator::And, [this] { return not_test(); });
  }
  template <class F>
  Expr bool_chain(const char* kw, Operator code, F next) {
    const Token start = cur();
    Expr first = next();
    if (!at_kw(kw)) return first;
    Expr e = node(Ex::BoolOp, start);
    e.op = code;
    e.kids.push_back(std::move(first));
    while (at_kw(kw)) {
      ++i_;
      e.kids.push_back(next());
    }
    return e;
  }
  Expr not_test() {
    if (at_kw("not")) {
      Expr e = node(Ex::Unary, cur());
      ++i_;
      e.op = Operator::Not;
      const Nest operand = nest_expression();
      e.kids.push_back(not_test());
      return e;
    }
    return comparison();
  }
  // The comparison operator token `t` ("<", "==", ...), if it is one.
  static bool comparison_op(std::string_view t, Comparison* o) {
    for (Comparison c :
         {Comparison::Lt, Comparison::Le, Comparison::Gt, Comparison::Ge, Comparison::Eq, Comparison::Ne})
      if (t == text(c)) return (*o = c, true);
    return false;
  }
  Expr comparison() {
    const Token start = cur();
    Expr first = bitor_();
    Expr e = node(Ex::Compare, start);
    e.kids.push_back(std::move(first));
    while (true) {
      Comparison o;
      if (cur().kind == Tk::Op && comparison_op(cur().text, &o)) {
        ++i_;
      } else if (at_kw("in")) {
        o = Comparison::In;
        ++i_;
      } else if (at_kw("not") && t_[i_ + 1].kind == Tk::Name && t_[i_ + 1].text == "in") {
        o = Comparison::NotIn;
        i_ += 2;
      } else if (at_kw("is")) {
        ++i_;
        o = Comparison::Is;
        if (at_kw("not")) {
          ++i_;
          o = Comparison::IsNot;
        }
      } else {
        break;
      }
      e.cmp.push_back(o);
      e.kids.push_back(bitor_());
    }
    if (e.cmp.empty()) return std::move(e.kids[0]);
    return e;
  }
  template <class F>
  Expr left_assoc(std::initializer_list<const char*> ops, F next) {
    const Token start = cur();
    Expr lhs = next();
    while (cur().kind == Tk::Op) {
      bool hit = false;
      for (const char* o : ops)
        if (cur().text == o) hit = true;
      if (!hit) break;
      Expr e = node(Ex::Bin, cur());
      e.line = start.line;
      e.column = start.column;
      e.op = binary(cur().text);
      ++i_;
      e.kids.push_back(std::move(lhs));
      e.kids.push_back(next());
      lhs = std::move(e);
    }
    return lhs;
  }
  Expr bitor_() {
    return left_assoc({"|"}, [this] { return bitxor_(); });
  }
  Expr bitxor_() {
    return left_assoc({"^"}, [this] { return bitand_(); });
  }
  Expr bitand_() {
    return left_assoc({"&"}, [this] { return shift_(); });
  }
  Expr shift_() {
    return left_assoc({"<<", ">>"}, [this] { return arith(); });
  }
  Expr arith() {
    return left_assoc({"+", "-"}, [this] { return term(); });
  }
  Expr term() {
    return left_assoc({"*", "/", "//", "%", "@"}, [this] { return factor(); });
  }
  Expr factor() {
    if (at_op("-") || at_op("+") || at_op("~")) {
      Expr e = node(Ex::Unary, cur());
      e.op = at_op("-") ? Operator::Neg : at_op("+") ? Operator::Pos : Operator::Invert;
      ++i_;
      const Nest operand = nest_expression();
      e.kids.push_back(factor());
      return e;
    }
    return power();
  }
  Expr power() {
    const Token start = cur();
    Expr base = primary();
    if (!at_op("**")) return base;
    Expr e = node(Ex::Bin, start);
    e.op = Operator::Pow;
    ++i_;
    e.kids.push_back(std::move(base));
    const Nest exponent = nest_expression();
    e.kids.push_back(factor());
    return e;
  }
  Expr primary() {
    const Token start = cur();
    Expr e = atom();
    while (true) {
      if (at_op("(")) {
        const Nest args = nest_expression();
        Expr c = node(Ex::Call, start);
        c.kids.push_back(std::move(e));
        ++i_;
        while (!at_op(")")) {
          if (at_op("*") || at_op("**")) error_here("*args and **kwargs are not supported");
          if (at(Tk::Name) && t_[i_ + 1].kind == Tk::Op && t_[i_ + 1].text == "=") {
            std::string k = t_[i_].text;
            i_ += 2;
            c.kw.push_back(Keyword{std::move(k), test()});
          } else {
            if (!c.kw.empty()) error_here("positional argument follows keyword argument");
            const Token at_arg = cur();
            Expr a = test();
            if (at_kw("for")) a = comprehension(std::move(a), at_arg);
            c.kids.push_back(std::move(a));
          }
          if (!at_op(",")) break;
          ++i_;
        }
        expect_op(")");
        e = std::move(c);
      } else if (at_op("[")) {
        const Nest index = nest_expression();
        Expr s = node(Ex::Subscript, start);
        s.kids.push_back(std::move(e));
        ++i_;
        const Token idx_start = cur();
        std::vector<Expr> items;
        bool comma = false;
        while (!at_op("]")) {
          items.push_back(subscript_item());
          if (!at_op(",")) break;
          comma = true;
          ++i_;
        }
        expect_op("]");
        if (items.empty()) fail(idx_start.line, idx_start.column, "empty subscript");
        if (items.size() == 1 && !comma) {
          s.kids.push_back(std::move(items[0]));
        } else {
          Expr tup = node(Ex::Tuple, idx_start);
          tup.kids = std::move(items);
          s.kids.push_back(std::move(tup));
        }
        e = std::move(s);
      } else if (at_op(".")) {
        ++i_;
        Expr a = node(Ex::Attr, start);
        a.name = expect_name();
        a.kids.push_back(std::move(e));
        e = std::move(a);
      } else {
        return e;
      }
    }
  }
  Expr subscript_item() {
    const Token start = cur();
    Expr lower = node(Ex::None, start);
    bool has_lower = false;
    if (!at_op(":")) {
      lower = test();
      has_lower = true;
      if (!at_op(":")) return lower;
    }
    Expr sl = node(Ex::Slice, start);
    ++i_;  // ':'
    Expr upper = node(Ex::None, cur()), step = node(Ex::None, cur());
    if (!at_op("]") && !at_op(",") && !at_op(":")) upper = test();
    if (at_op(":")) {
      ++i_;
      if (!at_op("]") && !at_op(",")) step = test();
    }
    (void)has_lower;
    sl.kids.push_back(std::move(lower));
    sl.kids.push_back(std::move(upper));
    sl.kids.push_back(std::move(step));
    return sl;
  }
  Expr comprehension(Expr elt, const Token& start) {
    Expr c = node(Ex::ListComp, start);
    c.kids.push_back(std::move(elt));
    const int outer = nesting_;
    while (at_kw("for")) {
      if (++nesting_ > kMaxExpressionNesting) error_here("expression nested too deeply");  // a loop per `for`
      ++i_;
      Comprehension g;
      g.target = target_list();
      if (!at_kw("in")) error_here("expected 'in'");
      ++i_;
      g.iter = or_test();
      while (at_kw("if")) {
        ++i_;
        g.ifs.push_back(or_test());
      }
      c.comps.push_back(std::move(g));
    }
    nesting_ = outer;
    return c;
  }
  Expr atom() {
    const Token& t = cur();
    const Nest inside = nest_expression();
    switch (t.kind) {
      case Tk::Number: {
        Expr e = node(t.is_int ? Ex::Int : Ex::Float, t);
        e.ival = t.ival;
        e.fval = t.is_int ? static_cast<double>(t.ival) : t.fval;
        ++i_;
        return e;
      }
      case Tk::String: {
        Expr e = node(Ex::Str, t);
        while (at(Tk::String)) e.name += t_[i_++].text;  // implicit concatenation
        return e;
      }
      case Tk::Name: {
        if (t.text == "True" || t.text == "False" || t.text == "None") {
          Expr e = node(t.text == "True" ? Ex::True : t.text == "False" ? Ex::False : Ex::None, t);
          ++i_;
          return e;
        }
        if (keywords().count(t.text)) error_here("unexpected keyword");
        Expr e = node(Ex::Name, t);
        e.name = t.text;
        ++i_;
        return e;
      }
      case Tk::Op:
        if (t.text == "...") {
          Expr e = node(Ex::Ellipsis, t);
          ++i_;
          return e;
        }
        if (t.text == "(") {
          const Token start = t;
          ++i_;
          if (at_op(")")) {
            ++i_;
            return node(Ex::Tuple, start);
          }
          Expr first = test();
          if (at_kw("for")) {
            Expr c = comprehension(std::move(first), start);
            expect_op(")");
            return c;
          }
          if (at_op(")")) {
            ++i_;
            return first;
          }
          Expr tup = node(Ex::Tuple, start);
          tup.kids.push_back(std::move(first));
          while (at_op(",")) {
            ++i_;
            if (at_op(")")) break;
            tup.kids.push_back(test());
          }
          expect_op(")");
          return tup;
        }
        if (t.text == "[") {
          const Token start = t;
          ++i_;
          Expr l = node(Ex::List, start);
          if (at_op("]")) {
            ++i_;
            return l;
          }
          Expr first = test();
          if (at_kw("for")) {
            Expr c = comprehension(std::move(first), start);
            expect_op("]");
            return c;
          }
          l.kids.push_back(std::move(first));
          while (at_op(",")) {
            ++i_;
            if (at_op("]")) break;
            l.kids.push_back(test());
          }
          expect_op("]");
          return l;
        }
        if (t.text == "{") {
          Expr e = node(Ex::Dict, t);
          int depth = 0;
          do {
            if (at_op("{") || at_op("(") || at_op("[")) ++depth;
            if (at_op("}") || at_op(")") || at_op("]")) --depth;
            ++i_;
          } while (depth > 0 && !at(Tk::End));
          return e;
        }
        break;
      default: break;
    }
    error_here("invalid syntax");
  }
};

}  // namespace

Expr::Expr() = default;
Expr::Expr(Expr&&) noexcept = default;
Expr& Expr::operator=(Expr&&) noexcept = default;

Expr::~Expr() {
  if (kids.empty()) return;
  std::vector<Expr> pending = std::move(kids);
  while (!pending.empty()) {
    Expr e = std::move(pending.back());
    pending.pop_back();
    for (Expr& k : e.kids) pending.push_back(std::move(k));
    e.kids.clear();  // moved-from children: nothing below them
  }
}

const char* text(Operator o) {
  static const char* const names[] = {"",  "+", "-",  "*",  "/", "//", "%",   "**", "@",   "&",
                                      "|", "^", "<<", ">>", "-", "+",  "not", "~",  "and", "or"};
  return names[static_cast<std::size_t>(o)];
}

const char* text(Comparison c) {
  static const char* const names[] = {"<", "<=", ">", ">=", "==", "!=", "in", "not in", "is", "is not"};
  return names[static_cast<std::size_t>(c)];
}

Module parse(std::string_view text) {
  Module m;
  std::size_t b = 0;
  while (b <= text.size()) {
    std::size_t e = text.find('\n', b);
    if (e == std::string_view::npos) e = text.size();
    std::string line(text.substr(b, e - b));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    m.lines.push_back(std::move(line));
    b = e + 1;
  }
  Parser p(detail::lex(text, m));
  m.body = p.module();
  return m;
}

}  // namespace rekep::lang::syntax
