// Forward evaluation and reverse sweep of a compiled constraint tape.
#include "lang/tape.hpp"

#include <cstring>
#include <limits>
#include <sstream>

#include "lang/ops.hpp"

namespace rekep::lang {

namespace ops {
const char* name(Op o) {
  static const char* names[] = {
      "neg",  "abs", "sqrt", "square", "sin", "cos", "tan", "arcsin",  "arccos",  "arctan",  "exp", "log",
      "sign", "not", "add",  "sub",    "mul", "div", "pow", "arctan2", "maximum", "minimum", "mod", "floordiv",
      "lt",   "le",  "gt",   "ge",     "eq",  "ne",  "and", "or",      "select",  "grasp"};
  return o < NumOps ? names[o] : "?";
}
}  // namespace ops

void Tape::forward(const double* ee, const double* kp, GraspState held, double* v) const noexcept {
  std::memcpy(v, ee, 3 * sizeof(double));
  std::memcpy(v + 3, kp, 3 * static_cast<std::size_t>(k_) * sizeof(double));
  const std::size_t base = static_cast<std::size_t>(num_inputs());
  if (!consts_.empty()) std::memcpy(v + base, consts_.data(), consts_.size() * sizeof(double));
  double* out = v + base + consts_.size();
  for (const TapeNode& n : nodes_) {
    const auto o = static_cast<ops::Op>(n.op);
    double r;
    switch (o) {  // the common cases inline, the rest through ops::apply
      case ops::Add: r = v[n.a] + v[n.b]; break;
      case ops::Sub: r = v[n.a] - v[n.b]; break;
      case ops::Mul: r = v[n.a] * v[n.b]; break;
      case ops::Square: r = v[n.a] * v[n.a]; break;
      case ops::Sqrt: r = std::sqrt(v[n.a]); break;
      case ops::Div: r = v[n.a] / v[n.b]; break;
      case ops::Neg: r = -v[n.a]; break;
      case ops::Grasp: {
        const auto i = static_cast<std::size_t>(n.a);
        r = (i < held.size() && held[i]) ? 0.0 : 1.0;
        break;
      }
      default: r = ops::apply(o, v[n.a], v[n.b], v[n.c]); break;
    }
    *out++ = r;
  }
}

double Tape::value(const double* ee, const double* kp, GraspState held, Workspace& ws) const noexcept {
  if (ws.size() < workspace_size()) return std::numeric_limits<double>::quiet_NaN();
  forward(ee, kp, held, ws.v_.data());
  return ws.v_[static_cast<std::size_t>(out_)];
}

double Tape::gradient(const double* ee, const double* kp, GraspState held, Workspace& ws, double* d_ee,
                      double* d_kp) const noexcept {
  const std::size_t nin = static_cast<std::size_t>(num_inputs());
  if (ws.size() < workspace_size()) {
    for (int i = 0; i < 3; ++i) d_ee[i] = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i + 3 < nin; ++i) d_kp[i] = std::numeric_limits<double>::quiet_NaN();
    return std::numeric_limits<double>::quiet_NaN();
  }
  double* v = ws.v_.data();
  double* g = ws.adj_.data();
  forward(ee, kp, held, v);
  const std::size_t total = workspace_size();
  std::memset(g, 0, total * sizeof(double));
  g[out_] = 1.0;
  const std::size_t base = nin + consts_.size();
  for (std::size_t k = nodes_.size(); k-- > 0;) {
    const TapeNode& n = nodes_[k];
    const double w = g[base + k];
    if (w == 0) continue;
    const double y = v[base + k];
    const double a = v[n.a];
    switch (static_cast<ops::Op>(n.op)) {
      case ops::Neg: g[n.a] -= w; break;
      case ops::Abs: g[n.a] += w * (a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0); break;
      case ops::Sqrt: g[n.a] += y == 0 ? 0.0 : w * 0.5 / y; break;  // subgradient 0 at 0 (norm of a zero vector)
      case ops::Square: g[n.a] += w * 2.0 * a; break;
      case ops::Sin: g[n.a] += w * std::cos(a); break;
      case ops::Cos: g[n.a] -= w * std::sin(a); break;
      case ops::Tan: g[n.a] += w * (1.0 + y * y); break;
      case ops::Asin: g[n.a] += w / std::sqrt(1.0 - a * a); break;
      case ops::Acos: g[n.a] -= w / std::sqrt(1.0 - a * a); break;
      case ops::Atan: g[n.a] += w / (1.0 + a * a); break;
      case ops::Exp: g[n.a] += w * y; break;
      case ops::Log: g[n.a] += w / a; break;
      case ops::Add:
        g[n.a] += w;
        g[n.b] += w;
        break;
      case ops::Sub:
        g[n.a] += w;
        g[n.b] -= w;
        break;
      case ops::Mul:
        g[n.a] += w * v[n.b];
        g[n.b] += w * a;
        break;
      case ops::Div:
        g[n.a] += w / v[n.b];
        g[n.b] -= w * y / v[n.b];
        break;
      case ops::Pow: {
        const double b = v[n.b];
        if (b != 0) g[n.a] += w * b * ops::np_power(a, b - 1.0);
        if (n.b >= static_cast<std::int32_t>(nin + consts_.size()) || n.b < static_cast<std::int32_t>(nin))
          if (y != 0) g[n.b] += w * y * std::log(a);  // only when the exponent is not a constant
        break;
      }
      case ops::Atan2: {
        const double b = v[n.b], r2 = a * a + b * b;
        g[n.a] += w * b / r2;
        g[n.b] -= w * a / r2;
        break;
      }
      case ops::Maximum:
      case ops::Minimum:
        if (y == a || std::isnan(a))
          g[n.a] += w;
        else
          g[n.b] += w;
        break;
      case ops::Mod: {
        double m;
        g[n.a] += w;
        g[n.b] -= w * ops::np_floordiv(a, v[n.b], &m);
        break;
      }
      case ops::Select:
        if (v[n.c] != 0)
          g[n.a] += w;
        else
          g[n.b] += w;
        break;
      default: break;  // sign, not, floordiv, comparisons, logic, grasp: zero derivative
    }
  }
  std::memcpy(d_ee, g, 3 * sizeof(double));
  std::memcpy(d_kp, g + 3, (nin - 3) * sizeof(double));
  return v[out_];
}

std::string Tape::listing() const {
  std::ostringstream o;
  const int nin = num_inputs();
  auto slot = [&](std::int32_t s) {
    std::ostringstream t;
    if (s < 3)
      t << "end_effector[" << s << "]";
    else if (s < nin)
      t << "keypoints[" << (s - 3) / 3 << "," << (s - 3) % 3 << "]";
    else if (s < nin + static_cast<int>(consts_.size()))
      t << consts_[static_cast<std::size_t>(s - nin)];
    else
      t << "%" << s - nin - static_cast<int>(consts_.size());
    return t.str();
  };
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    const TapeNode& n = nodes_[k];
    const auto op = static_cast<ops::Op>(n.op);
    o << "%" << k << " = " << ops::name(op) << "(";
    if (op == ops::Grasp)
      o << n.a;
    else if (ops::is_unary(op))
      o << slot(n.a);
    else if (ops::is_binary(op))
      o << slot(n.a) << ", " << slot(n.b);
    else
      o << slot(n.c) << " ? " << slot(n.a) << " : " << slot(n.b);
    o << ")\n";
  }
  o << "return " << slot(out_) << "\n";
  return o.str();
}

}  // namespace rekep::lang
