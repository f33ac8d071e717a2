// `rekep bench sim`: physics steps per second of the pen-in-holder scene (Panda holding its posture, 20 Hz
// control, gravity compensation, grasp checks), offscreen render time per frame (RGB + depth + segmentation) at
// 640×480 and 320×240, and the ESDF recompute time.
#include <chrono>
#include <memory>
#include <sstream>

#include "bench.hpp"
#include "commands.hpp"
#include "runner/data_path.hpp"
#include "sim/mujoco_env.hpp"

namespace rekep::app {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void add_sim_bench(BenchRegistry& r) {
  auto task = std::make_shared<std::string>("pen");
  auto frames = std::make_shared<int>(20);
  CLI::App* sub =
      r.add("sim", "pen scene: physics steps/s, render ms per frame (RGB+depth+seg), ESDF ms", [task, frames] {
        auto env = sim::make_panda_env(sim::load_task(runner::resolve_task_dir(*task)));
        const std::string camera = env->task().vlm_camera;
        // Physics: 4 simulated seconds with the arm holding still.
        const long s0 = env->physics_steps();
        auto t0 = std::chrono::steady_clock::now();
        env->sleep(4.0);
        const double steps_per_s = double(env->physics_steps() - s0) / seconds_since(t0);
        // Rendering: one warm-up frame, then the mean of `frames`.
        const auto render_ms = [&](int w, int h) {
          env->render(camera, w, h);
          const auto t = std::chrono::steady_clock::now();
          for (int i = 0; i < *frames; ++i) env->render(camera, w, h);
          return 1e3 * seconds_since(t) / *frames;
        };
        const double ms640 = render_ms(640, 480), ms320 = render_ms(320, 240);
        // ESDF: nudge the holder so the cache is stale, then observe.
        const int holder = env->object_id("holder");
        std::vector<double> esdf_ms;
        for (int i = 0; i < 5; ++i) {
          math::Pose p = env->object_pose(holder);
          p.position.x() += (i % 2 ? -0.01 : 0.01);
          env->set_object_pose(holder, p);
          const auto t = std::chrono::steady_clock::now();
          env->observe();
          esdf_ms.push_back(1e3 * seconds_since(t));
        }
        BenchReport rep;
        rep.figures = {{"physics_steps_per_s", steps_per_s},
                       {"render_ms_640x480", ms640},
                       {"render_ms_320x240", ms320},
                       {"esdf_ms", median(esdf_ms)},
                       {"timestep_s", 0.002}};
        std::ostringstream t;
        t << "pen scene physics (Panda holding, 500 Hz)   " << steps_per_s << " steps/s (" << steps_per_s * 0.002
          << "x real time)\n"
          << "render RGB+depth+seg 640x480 (" << camera << ")   " << ms640 << " ms/frame\n"
          << "render RGB+depth+seg 320x240 (" << camera << ")   " << ms320 << " ms/frame\n"
          << "ESDF recompute (observe, median of 5)   " << median(esdf_ms) << " ms\n";
        rep.table = t.str();
        return rep;
      });
  sub->add_option("--task", *task, "task name under tasks/ or a task folder");
  sub->add_option("--frames", *frames, "frames timed per resolution");
}

}  // namespace rekep::app
