// How a part's config struct describes its fields, so that one YAML reader/writer (config/yaml.cpp) serves all.
//
// Every config struct has a member
//     template <class V> void visit(V& v) {
//       v("sampling_maxfun", sampling_maxfun, "objective calls in the first (global) solve");
//       v("stage_advance", stage_advance, "when a stage ends", Choices<StageAdvance>{{...}, {...}});
//       v("ik", ik, "inverse kinematics");   // a nested config struct: a YAML mapping
//     }
// Field types: bool, int, double, std::string, std::vector<double>, std::vector<int>, Eigen::Vector3d,
// enums (with their names), and nested structs that have `visit`. Defaults live in the member initialisers.
#pragma once

#include <initializer_list>
#include <utility>

namespace rekep::config {

template <class E>
using Choices = std::initializer_list<std::pair<E, const char*>>;

}  // namespace rekep::config
