// How a part's config struct describes its fields, so that one YAML reader/writer (config/yaml_io.hpp) serves all.
//
// Every config struct has a member
//     template <class V> void visit(V& v) {
//       v("sampling_maxfun", sampling_maxfun, "objective calls in the first (global) solve", config::at_least(1));
//       v("stage_advance", stage_advance, "when a stage ends", Choices<StageAdvance>{{...}, {...}});
//       v("ik", ik, "inverse kinematics");   // a nested config struct: a YAML mapping
//     }
// Field types: bool, int, double, std::string, std::vector<double>, std::vector<int>, Eigen::Vector3d,
// enums (with their names), and nested structs that have `visit`. Defaults live in the member initialisers.
// Every numeric field (int, double, and the vectors, element by element) names the Range of values it accepts;
// the loader rejects a value outside it (config::validate), and a numeric field without one does not compile.
// A struct whose fields constrain each other also has
//     template <class C> void check(C& c) const { c.ordered("bounds_min", bounds_min, "bounds_max", bounds_max); }
// (`c.require(ok, key, value, "must ...")` for any other rule), run after its fields are checked.
#pragma once

#include <charconv>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace rekep::config {

// What loading a config throws (config/config.hpp): names the file or source, the dotted key and what is wrong.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

template <class E>
using Choices = std::initializer_list<std::pair<E, const char*>>;

// The values a numeric field accepts: an interval, each end open or closed. Infinite ends are always open, so
// every range rejects ±inf and NaN.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  bool lo_open = true;
  double hi = std::numeric_limits<double>::infinity();
  bool hi_open = true;

  constexpr Range up_to(double h) const { return {lo, lo_open, h, false}; }  // the same, with upper end ] h
  constexpr Range below(double h) const { return {lo, lo_open, h, true}; }   // the same, with upper end ) h
  constexpr bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  // Interval notation, e.g. "[1, inf)", "(0.01, 50000]".
  std::string text() const {
    return std::string(lo_open ? "(" : "[") + number(lo) + ", " + number(hi) + (hi_open ? ")" : "]");
  }

 private:
  static std::string number(double x) {
    if (x == std::numeric_limits<double>::infinity()) return "inf";
    if (x == -std::numeric_limits<double>::infinity()) return "-inf";
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
  }
};

constexpr Range at_least(double lo) { return Range{lo, false}; }                  // [lo, inf)
constexpr Range above(double lo) { return Range{lo, true}; }                      // (lo, inf)
constexpr Range between(double lo, double hi) { return at_least(lo).up_to(hi); }  // [lo, hi]
inline constexpr Range finite{};                                                  // any finite number
inline constexpr Range positive = above(0);            // weights that must act, steps, tolerances, durations
inline constexpr Range non_negative = at_least(0);     // weights (0 = term off), margins, counts that may be 0
inline constexpr Range unit_interval = between(0, 1);  // fractions, probabilities

}  // namespace rekep::config
