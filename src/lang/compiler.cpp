// The compiler's entry points (ModuleCompiler) and the tape builder: a function's graph, run by the symbolic
// interpreter (compiler_interp.hpp), becomes a compact tape. NumPy's semantics are reproduced on static shapes:
// broadcasting, basic/advanced indexing, reductions, dtypes (bool/int/float64) for constants, Python scalars vs
// NumPy scalars. Nothing like it exists as a Debian library (the alternatives embed CPython), so it is written
// here. The parts: compiler_graph (graph, values), compiler_checker (static checks), compiler_broadcast,
// compiler_indexing, compiler_numpy (the function tables), compiler_eval (expressions), compiler_exec
// (statements).
#include "lang/compiler.hpp"

#include <algorithm>

#include "lang/compiler_interp.hpp"

namespace rekep::lang {

namespace compiler {

using namespace detail;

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
  static Tape build(const compiler::detail::Graph& g, int out, int k, int* max_row) {
    Tape t;
    t.k_ = k;
    const int nin = 3 + 3 * k;
    std::vector<char> live(g.nodes.size(), 0);
    live[static_cast<std::size_t>(out)] = 1;
    for (std::size_t i = g.nodes.size(); i-- > 0;) {
      if (!live[i]) continue;
      const compiler::detail::BNode& n = g.nodes[i];
      if (n.op == compiler::detail::kInput || n.op == compiler::detail::kConst) continue;
      if (n.op == ops::Grasp) continue;
      live[static_cast<std::size_t>(n.a)] = 1;
      if (n.b >= 0) live[static_cast<std::size_t>(n.b)] = 1;
      if (n.c >= 0) live[static_cast<std::size_t>(n.c)] = 1;
    }
    std::vector<std::int32_t> slot(g.nodes.size(), -1);
    for (int i = 0; i < nin; ++i) slot[static_cast<std::size_t>(i)] = i;
    for (std::size_t i = 0; i < g.nodes.size(); ++i)
      if (live[i] && g.nodes[i].op == compiler::detail::kConst) {
        slot[i] = nin + static_cast<std::int32_t>(t.consts_.size());
        t.consts_.push_back(g.nodes[i].val);
      }
    const std::int32_t base = nin + static_cast<std::int32_t>(t.consts_.size());
    for (std::size_t i = 0; i < g.nodes.size(); ++i) {
      const compiler::detail::BNode& n = g.nodes[i];
      if (!live[i]) continue;
      if (n.op == compiler::detail::kInput) {
        (i < 3 ? t.dep_ee_ : t.dep_kp_) = true;
        if (i >= 3) *max_row = std::max(*max_row, static_cast<int>(i - 3) / 3);
        continue;
      }
      if (n.op == compiler::detail::kConst) continue;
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
    fail(in.loc, "a constraint must return a scalar cost, but '" + def.name + "' returns an array of shape " +
                     shape_str(r.shape));
  int max_row = -1;
  Tape t = TapeBuilder::build(g, r.el[0], im.k, &max_row);
  im.max_used = std::max({im.max_used, in.max_grasp, max_row});
  return t;
}

}  // namespace compiler
}  // namespace rekep::lang
