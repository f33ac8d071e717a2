// `rekep bench math`: cost of the pose conversions that the solvers call in their hot loop.
#include <chrono>
#include <random>
#include <sstream>

#include "bench.hpp"
#include "commands.hpp"
#include "math/pose.hpp"

namespace rekep::app {

namespace {

template <class F>
double ns_per_call(int n, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f(i);
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / n;
}

}  // namespace

void add_math_bench(BenchRegistry& r) {
  r.add("math", "pose conversions: Euler xyz <-> quaternion <-> matrix (ns per call)", [] {
    constexpr int n = 200000;
    std::mt19937 rng(0);
    std::uniform_real_distribution<double> u(-3.14, 3.14);
    std::vector<math::Vec3> eul(1024);
    for (auto& e : eul) e = {u(rng), u(rng) / 2, u(rng)};
    volatile double sink = 0;
    const double to_quat = ns_per_call(n, [&](int i) { sink = sink + math::euler_xyz_to_quat(eul[i & 1023]).w(); });
    const double roundtrip = ns_per_call(
        n, [&](int i) { sink = sink + math::matrix_to_euler_xyz(math::euler_xyz_to_matrix(eul[i & 1023])).x(); });
    const double dist = ns_per_call(n, [&](int i) {
      sink = sink + math::rotation_distance(math::euler_xyz_to_matrix(eul[i & 1023]),
                                            math::euler_xyz_to_matrix(eul[(i + 1) & 1023]));
    });
    BenchReport rep;
    rep.figures = {
        {"euler_to_quat_ns", to_quat}, {"euler_matrix_roundtrip_ns", roundtrip}, {"rotation_distance_ns", dist}};
    std::ostringstream t;
    t << "euler xyz -> quaternion          " << to_quat << " ns\n"
      << "euler -> matrix -> euler         " << roundtrip << " ns\n"
      << "rotation distance (2 matrices)   " << dist << " ns\n";
    rep.table = t.str();
    return rep;
  });
}

}  // namespace rekep::app
