// Internal to the compiler: the symbolic interpreter. It executes a module's statements on Values whose elements
// are nodes of a Graph; its parts live in compiler_broadcast.cpp (elementwise operations), compiler_indexing.cpp,
// compiler_numpy.cpp (the supported functions, one table), compiler_eval.cpp (expressions) and
// compiler_exec.cpp (statements, calls).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "lang/compiler_graph.hpp"

namespace rekep::lang::compiler::detail {

using syntax::Ex;
using syntax::Expr;
using syntax::St;
using syntax::Stmt;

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
bool contains_jump(const std::vector<Stmt>& body, bool in_nested_loop = false);

struct IndexItem {
  enum K { Int, Slice, Ellipsis, NewAxis, Array } k;
  std::int64_t i = 0;
  std::optional<std::int64_t> start, stop, step;
  std::vector<int> shape;          // Array
  std::vector<std::int64_t> vals;  // Array
  Loc at;
};

class Interp;

// The arguments of one call of a supported function; fn is its name in messages ("np.mean", "len").
struct Call {
  const std::string& fn;
  const std::vector<Value>& args;
  const Kwargs& kw;
};

// A supported function: np.<name> (NumPy; "linalg.norm" for np.linalg.norm) or a Python built-in. The checker
// accepts exactly the names of these tables, and the interpreter checks a call's arity and keywords against
// its entry before calling the handler.
struct Function {
  static constexpr std::size_t kAny = SIZE_MAX;
  const char* name;
  std::size_t min_args, max_args;       // positional arguments (kAny: no upper bound)
  std::array<const char*, 2> keywords;  // keyword arguments it takes (nullptr: none)
  Value (*handler)(Interp& in, const Call& c);
};
const Function* numpy_function(std::string_view name);
const Function* builtin_function(std::string_view name);
// np.<name> is supported: a function, a constant (pi, e, inf, newaxis) or the linalg module.
bool is_numpy_name(std::string_view name);
// .<name> of an array (a property or a method) or of a list (append).
bool is_value_attribute(std::string_view name);

class Interp {
 public:
  Interp(Graph& g, const Env& globals, const Graph* globals_graph, std::vector<CompileError>* warnings)
      : g_(g), globals_(globals), globals_graph_(globals_graph), warnings_(warnings), graph_loc_(g.location()) {
    g_.set_location(&loc);
  }
  ~Interp() { g_.set_location(graph_loc_); }
  Interp(const Interp&) = delete;
  Interp& operator=(const Interp&) = delete;

  Loc loc;             // location of what is being compiled (for errors raised deep inside)
  int max_grasp = -1;  // highest keypoint index given to get_grasping_cost_by_keypoint_idx

  // compile a constraint: parameters bound to the inputs
  Value run_constraint(const Stmt& def);
  // module level: imports, constants, defs
  void run_module(const syntax::Module& m, Env& out);

  // The tables of supported functions (compiler_numpy.cpp); their handlers use the private helpers below.
  static const std::vector<Function>& numpy_table();
  static const std::vector<Function>& builtin_table();

 private:
  Graph& g_;
  const Env& globals_;
  const Graph* globals_graph_;
  std::vector<CompileError>* warnings_;
  const Loc* graph_loc_;  // the graph's location before this interpreter, restored after it
  Frame* frame_ = nullptr;
  std::vector<const Stmt*> stack_;
  std::size_t steps_ = 0;
  int splits_ = 0;  // input-dependent `if`s with a return being compiled, one inside another
  std::set<int> warned_;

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
      fail(loc,
           std::string(what) + " must be an integer, got " + (v.k == VK::Arr && v.scalar() ? "a float" : kind_name(v)));
    if (!g_.is_const(v.el[0]))
      fail(loc, std::string(what) + " must be a constant, not a value computed from the inputs");
    return static_cast<std::int64_t>(g_.val(v.el[0]));
  }

  // np.array semantics: nested lists/tuples of scalars and arrays -> one array
  Value as_float(Value v) {
    v.dt = DT::Float;
    return v;
  }
  // np.array semantics: nested lists/tuples of scalars and arrays -> one array
  Value to_array(const Value& v);
  Value numeric(const Value& v);  // lists and tuples as arrays; anything else but an array is an error
  Value list_of(std::vector<Value> items, VK k = VK::List);
  // Sets a list's depth and weight after its items changed; fails past kMaxListDepth / kMaxListValues.
  void measure(Value& list);
  void check_list(int depth, std::size_t weight);
  std::vector<Value> iterate(const Value& v);  // the items of a list/tuple, the rows of an array

  // ----- elementwise with broadcasting (compiler_broadcast.cpp) -------------------------------------------
  std::vector<int> broadcast_shape(const std::vector<int>& a, const std::vector<int>& b);
  // flat index into an array of shape `s` for each element of the broadcast shape `out`
  static std::vector<std::size_t> broadcast_index(const std::vector<int>& s, const std::vector<int>& out);
  template <class F>
  Value map2(const Value& a, const Value& b, DT dt, F f) {
    const std::vector<int> shape = broadcast_shape(a.shape, b.shape);
    check_size(numel(shape));
    const auto ia = broadcast_index(a.shape, shape), ib = broadcast_index(b.shape, shape);
    std::vector<int> el(ia.size());
    for (std::size_t i = 0; i < el.size(); ++i) el[i] = f(a.el[ia[i]], b.el[ib[i]]);
    return arr(shape, std::move(el), dt, a.py && b.py);
  }
  Value map1(const Value& a, ops::Op o, DT dt = DT::Float);
  // exact integer arithmetic on constants (Python int semantics), within int64
  std::int64_t int_op(syntax::Operator op, std::int64_t a, std::int64_t b);
  Value binop(syntax::Operator op, Value a, Value b);
  Value compare(syntax::Comparison c, Value a, Value b);
  // truth value: a constant, or a node (0/1 or any number; non-zero = true)
  int truth(const Value& v);
  // c ? a : b elementwise, for values of the same structure
  Value select(int c, const Value& a, const Value& b, const std::string& what);

  // ----- indexing (compiler_indexing.cpp) -----------------------------------------------------------------
  std::vector<IndexItem> index_items(const Expr& ix);
  void add_index_value(const Value& v, std::vector<IndexItem>& items, Loc at);
  std::int64_t normalize(std::int64_t i, int dim, std::size_t axis, bool kp);
  void check_keypoint_slice(const IndexItem& it, int dim, int len);
  // NumPy indexing on a static shape: the result's shape and, per result element, the flat source position.
  // `basic` is true when the result is a view (no integer arrays).
  std::pair<std::vector<int>, std::vector<std::size_t>> index_positions(const std::vector<int>& shape,
                                                                        std::vector<IndexItem> items, bool kp,
                                                                        bool* basic);
  Value subscript(const Value& base, const Expr& ix);

  // ----- NumPy functions and built-ins (compiler_numpy.cpp) -----------------------------------------------
  enum class Red { Sum, Mean, Max, Min };
  std::optional<int> axis_arg(const Value* v, std::size_t ndim);
  Value reduce(Value x, std::optional<int> axis, Red r);
  Value norm(Value x, const Value* ord, std::optional<int> axis);
  int dot_elems(const std::vector<int>& a, const std::vector<int>& b);
  Value matmul(Value a, Value b, bool allow_scalars);
  Value cross(Value a, Value b);
  Value stack(const Value& seq, int mode);  // 0 stack(axis 0), 1 vstack, 2 hstack / concatenate
  Value filled(const Value& shape_v, double fill);
  static const Value* kwarg(const Kwargs& kw, const std::string& name);
  Value reduction(const Call& c, Red r);        // np.mean/sum/max/min(x, axis)
  Value elementwise(const Call& c, ops::Op o);  // np.sqrt, np.sin, ...: float results
  Value np_array(const Call& c, bool as_view);  // np.array / np.asarray (a view of an array argument)
  int scalar_of(const Value& v);                // the node of a one-element value (float(), int(), bool())
  Value py_minmax(const std::vector<Value>& args, bool is_max, const std::string& fn);
  // fn: "np.<name>" or a built-in's name; arity and keywords checked against its table entry
  Value call_builtin(const std::string& fn, std::vector<Value> a, const Kwargs& kw);
  Value call_method(const Value& m, std::vector<Value> a, const Kwargs& kw);
  Value attribute(const Value& base, const std::string& attr);

  // ----- expressions (compiler_eval.cpp) ------------------------------------------------------------------
  Value lookup(const std::string& n, const Expr& e);
  // module-level values live in the module's graph: re-create their constants here
  Value import_global(Value v);
  Value eval(const Expr& e);
  // A left-deep chain (a + b + c ..., x[0][1], f(x).y(z)) evaluated bottom-up in a loop, not by recursion.
  Value eval_chain(const Expr& top);
  bool chain_link(const Expr& e) const;   // e applies to the value of its first child (e.kids[0])
  bool list_append(const Expr& e) const;  // e is `name.append(x)` on a local list
  void comprehension(const Expr& e, std::size_t level, std::vector<Value>& out);
  Value call(const Expr& e);
  Value call_value(const Expr& e, Value f);  // the call e of the callee's value f

  // ----- statements (compiler_exec.cpp) -------------------------------------------------------------------
  void step();
  void bind(const Expr& target, const Value& v);
  Flow exec_seq(const std::vector<const Stmt*>& seq);
  Flow exec_list(const std::vector<Stmt>& body);
  Flow exec(const Stmt& s);
  Value call_function(const Stmt& def, std::vector<Value> args, const Kwargs& kw);
  void warn(const Stmt& s, const std::string& msg);
};

}  // namespace rekep::lang::compiler::detail
