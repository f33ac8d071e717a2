// Internal: the tape's scalar operations, with NumPy's float64 semantics, shared by the evaluator and the
// compiler's constant folding (so a folded constant is bit-identical to what the tape would compute).
#pragma once

#include <cmath>
#include <cstdint>

namespace rekep::lang::ops {

enum Op : std::uint8_t {
  // unary (a)
  Neg,
  Abs,
  Sqrt,
  Square,
  Sin,
  Cos,
  Tan,
  Asin,
  Acos,
  Atan,
  Exp,
  Log,
  Sign,
  Not,
  // binary (a, b)
  Add,
  Sub,
  Mul,
  Div,
  Pow,
  Atan2,
  Maximum,
  Minimum,
  Mod,
  FloorDiv,
  Lt,
  Le,
  Gt,
  Ge,
  Eq,
  Ne,
  And,
  Or,
  // ternary: c != 0 ? a : b
  Select,
  // get_grasping_cost_by_keypoint_idx(a): 0 if keypoint a's object is held, else 1 (a is an index, not a slot)
  Grasp,
  NumOps
};

inline bool is_unary(Op o) { return o <= Not; }
inline bool is_binary(Op o) { return o >= Add && o <= Or; }

// numpy's npy_divmod (float64): floor division and floor modulo, the sign of the modulus follows b.
inline double np_floordiv(double a, double b, double* modulus) {
  double mod = std::fmod(a, b);
  if (b == 0) {
    *modulus = mod;
    return a / b;
  }
  double div = (a - mod) / b;
  if (mod != 0) {
    if ((b < 0) != (mod < 0)) {
      mod += b;
      div -= 1.0;
    }
  } else {
    mod = std::copysign(0.0, b);
  }
  double floordiv;
  if (div != 0) {
    floordiv = std::floor(div);
    if (div - floordiv > 0.5) floordiv += 1.0;
  } else {
    floordiv = std::copysign(0.0, a / b);
  }
  *modulus = mod;
  return floordiv;
}

inline double np_maximum(double a, double b) {
  if (std::isnan(a)) return a;
  if (std::isnan(b)) return b;
  return a >= b ? a : b;
}
inline double np_minimum(double a, double b) {
  if (std::isnan(a)) return a;
  if (std::isnan(b)) return b;
  return a <= b ? a : b;
}
inline double np_sign(double a) { return a > 0 ? 1.0 : a < 0 ? -1.0 : a == 0 ? 0.0 : a; }
inline double np_power(double a, double b) {
  if (b == 2.0) return a * a;  // numpy's fast paths
  if (b == 0.5) return std::sqrt(a);
  if (b == 1.0) return a;
  if (b == -1.0) return 1.0 / a;
  return std::pow(a, b);
}

inline double apply(Op o, double a, double b, double c) {
  double m = 0;
  switch (o) {
    case Neg: return -a;
    case Abs: return std::fabs(a);
    case Sqrt: return std::sqrt(a);
    case Square: return a * a;
    case Sin: return std::sin(a);
    case Cos: return std::cos(a);
    case Tan: return std::tan(a);
    case Asin: return std::asin(a);
    case Acos: return std::acos(a);
    case Atan: return std::atan(a);
    case Exp: return std::exp(a);
    case Log: return std::log(a);
    case Sign: return np_sign(a);
    case Not: return a == 0 ? 1.0 : 0.0;
    case Add: return a + b;
    case Sub: return a - b;
    case Mul: return a * b;
    case Div: return a / b;
    case Pow: return np_power(a, b);
    case Atan2: return std::atan2(a, b);
    case Maximum: return np_maximum(a, b);
    case Minimum: return np_minimum(a, b);
    case Mod:
      if (b == 0) return std::fmod(a, b);
      np_floordiv(a, b, &m);
      return m;
    case FloorDiv: return np_floordiv(a, b, &m);
    case Lt: return a < b ? 1.0 : 0.0;
    case Le: return a <= b ? 1.0 : 0.0;
    case Gt: return a > b ? 1.0 : 0.0;
    case Ge: return a >= b ? 1.0 : 0.0;
    case Eq: return a == b ? 1.0 : 0.0;
    case Ne: return a != b ? 1.0 : 0.0;
    case And: return (a != 0 && b != 0) ? 1.0 : 0.0;
    case Or: return (a != 0 || b != 0) ? 1.0 : 0.0;
    case Select: return c != 0 ? a : b;
    default: return std::nan("");
  }
}

const char* name(Op o);

}  // namespace rekep::lang::ops
