// MujocoEnv, the success criterion: what each condition measures during the run (monitors) and the report at its
// end (the parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace rekep::sim {

using namespace internal;

void MujocoEnv::Impl::build_monitors() {
  const mjModel* mm = m();
  const std::string file = (task.dir / "task.yaml").string();
  for (std::size_t i = 0; i < task.success.size(); ++i) {
    const SuccessCondition& c = task.success[i];
    const std::string where = file + ": success[" + std::to_string(i) + "] (" + c.name + ")";
    Monitor mon;
    if (c.kind == ConditionKind::not_disturbed) {
      mon.watched_geom.assign(mm->ngeom, 0);
      for (const std::string& name : c.bodies) {
        const int b = mj_name2id(mm, mjOBJ_BODY, name.c_str());
        if (b <= 0) throw TaskError(where + ".bodies: the scene has no body '" + name + "'");
        mon.bodies.push_back(b);
        mon.body_object.push_back(task.object_index(name));
        for (int g = 0; g < mm->ngeom; ++g) mon.watched_geom[g] |= in_subtree(mm, mm->geom_bodyid[g], b);
      }
    } else if (c.kind == ConditionKind::held_near) {  // the node held, then the node it is brought to
      mon.bodies = {body_of(node_id(c.body, "success[" + std::to_string(i) + "].body")),
                    body_of(node_id(c.near, "success[" + std::to_string(i) + "].near"))};
    } else if (c.kind == ConditionKind::particles_in) {
      mon.bodies = loose_bodies(c.particles);
      if (mon.bodies.empty())
        throw TaskError(where + ".particles: no free body of the scene is named '" + c.particles + "…'");
    }
    monitors.push_back(std::move(mon));
  }
}

// Starts the run's measurements: reference poses now, maxima zero.
void MujocoEnv::Impl::reset_monitors() {
  for (Monitor& mon : monitors) {
    mon.reference.clear();
    for (int b : mon.bodies) mon.reference.push_back(body_pose(d, b));
    mon.displacement = mon.rotation = mon.force = mon.tilt = mon.force_time = mon.contact_time = mon.depth = 0;
    mon.contacts = 0;
    mon.force_pair.clear();
  }
}

// A geom of an arm or of an object an arm holds (what "the robot pushed it" counts).
bool MujocoEnv::Impl::robot_side(int g) const {
  if (arm_geom[g]) return true;
  const int o = geom_object[g];
  return o >= 0 && std::any_of(arms.begin(), arms.end(), [&](const Arm& a) { return a.held == o; });
}

// The arm whose side geom g is on (its own links, or the object it holds), or -1 (no_self_collision).
int MujocoEnv::Impl::arm_side(int g) const {
  if (geom_arm[g] >= 0) return geom_arm[g];
  const int o = geom_object[g];
  if (o < 0) return -1;
  for (std::size_t a = 0; a < arms.size(); ++a)
    if (arms[a].held == o) return int(a);
  return -1;
}

std::string MujocoEnv::Impl::geom_label(int g) const {
  const char* b = mj_id2name(m(), mjOBJ_BODY, m()->geom_bodyid[g]);
  return geom_name(m(), g) + " (" + (b ? b : "?") + ")";
}

// After each physics step: the maxima of not_disturbed, upright and no_self_collision.
void MujocoEnv::Impl::update_monitors() {
  for (std::size_t i = 0; i < monitors.size(); ++i) {
    Monitor& mon = monitors[i];
    const SuccessCondition& c = task.success[i];
    if (c.kind == ConditionKind::not_disturbed) {
      for (std::size_t k = 0; k < mon.bodies.size(); ++k) {
        const int o = mon.body_object[k];
        if (o >= 0 && scripted[o]) continue;  // a scripted disturbance is moving it: not the arm's doing
        const math::Pose p = body_pose(d, mon.bodies[k]);
        mon.displacement = std::max(mon.displacement, (p.position - mon.reference[k].position).norm());
        mon.rotation = std::max(mon.rotation, math::rotation_distance(p.orientation, mon.reference[k].orientation));
      }
      for (int k = 0; k < d->ncon; ++k) {
        const int g1 = d->contact[k].geom1, g2 = d->contact[k].geom2;
        if (!((robot_side(g1) && mon.watched_geom[g2]) || (robot_side(g2) && mon.watched_geom[g1]))) continue;
        mjtNum f[6];
        mj_contactForce(m(), d, k, f);
        const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        if (fn <= mon.force) continue;
        mon.force = fn;
        mon.force_time = d->time;
        const bool first = robot_side(g1) && mon.watched_geom[g2];
        mon.force_pair = geom_label(first ? g1 : g2) + " on " + geom_label(first ? g2 : g1);
      }
    } else if (c.kind == ConditionKind::no_self_collision) {
      // The arm model's geoms do not collide with another arm's (contype 2, conaffinity 1: an arm never touches
      // itself, so neither another arm), so overlaps are found here by MuJoCo's narrow phase, pair by pair.
      std::array<std::vector<int>, 2> side;
      for (int a = 0; a < 2 && a < int(arms.size()); ++a) {
        side[a] = arm_collision_geoms[a];
        if (arms[a].held >= 0 && node_of(arms[a].held) < 0)
          side[a].insert(side[a].end(), objects[arms[a].held].geoms.begin(), objects[arms[a].held].geoms.end());
      }
      double deepest = 0;
      int pair[2] = {-1, -1};
      mjContact con[mjMAXCONPAIR];
      for (int g1 : side[0])
        for (int g2 : side[1]) {
          const Eigen::Map<const Eigen::Vector3d> p1(d->geom_xpos + 3 * g1), p2(d->geom_xpos + 3 * g2);
          if ((p1 - p2).norm() > m()->geom_rbound[g1] + m()->geom_rbound[g2]) continue;
          int a = g1, b = g2;
          if (m()->geom_type[a] > m()->geom_type[b]) std::swap(a, b);
          const mjfCollision f = mjCOLLISIONFUNC[m()->geom_type[a]][m()->geom_type[b]];
          if (!f) continue;
          const int n = f(m(), d, con, a, b, 0);
          for (int k = 0; k < n; ++k)
            if (con[k].dist < 0 && -con[k].dist > deepest) deepest = -con[k].dist, pair[0] = g1, pair[1] = g2;
        }
      if (pair[0] >= 0) {
        ++mon.contacts;
        mon.contact_time += m()->opt.timestep;
        if (deepest > mon.depth) {
          mon.depth = deepest;
          mon.force_time = d->time;
          mon.force_pair = geom_label(pair[0]) + " and " + geom_label(pair[1]);
        }
      }
    } else if (c.kind == ConditionKind::upright) {
      const math::Pose p = free_pose(c.object);
      if (c.frame >= 0 && (p.position - free_pose(c.frame).position).head<2>().norm() <= c.near_radius) continue;
      mon.tilt = std::max(mon.tilt, std::acos(std::clamp((p.orientation * c.axis).z(), -1.0, 1.0)));
    }
  }
}

// A scripted disturbance of `object` ended: where it left it is the new reference of not_disturbed.
void MujocoEnv::Impl::rebase_monitors(int object) {
  for (Monitor& mon : monitors)
    for (std::size_t k = 0; k < mon.body_object.size(); ++k)
      if (mon.body_object[k] == object) mon.reference[k] = body_pose(d, mon.bodies[k]);
}

double ConditionReport::value(const std::string& key) const {
  for (const auto& [k, v] : measured)
    if (k == key) return v;
  throw std::out_of_range("condition '" + name + "' measured no '" + key + "'");
}

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Distance (m) of p outside the box [lo, hi]; 0 inside.
double outside_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

std::string vec_text(const Eigen::Vector3d& v) {
  std::ostringstream o;
  o << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return o.str();
}

}  // namespace

SuccessReport MujocoEnv::check_success() const {
  const Impl& s = *impl_;
  if (s.task.success.empty()) throw TaskError(s.task.dir.string() + "/task.yaml: the task has no 'success' criterion");
  SuccessReport report;
  for (std::size_t i = 0; i < s.task.success.size(); ++i) {
    const SuccessCondition& c = s.task.success[i];
    const Impl::Monitor& mon = s.monitors[i];
    ConditionReport r;
    r.name = c.name;
    r.kind = kind_name(c.kind);
    std::ostringstream m;  // what failed, "; "-separated
    const math::Pose obj = c.object >= 0 ? object_pose(c.object) : math::Pose{};
    const math::Pose frame = c.frame >= 0 ? object_pose(c.frame) : math::Pose{};
    switch (c.kind) {
      case ConditionKind::upright_in_container: {
        const double tilt = std::acos(std::clamp(std::abs((obj.orientation * c.axis).z()), 0.0, 1.0));
        const Eigen::Vector3d a = obj * c.end_a, b = obj * c.end_b;
        const Eigen::Vector3d lower = frame.inverse() * (a.z() < b.z() ? a : b);
        r.measured = {{"tilt_deg", tilt * kRadToDeg},
                      {"lower_end_radius", lower.head<2>().norm()},
                      {"lower_end_height", lower.z()}};
        r.limits = {{"tilt_deg", -INFINITY, c.max_tilt * kRadToDeg},
                    {"lower_end_radius", -INFINITY, c.opening_radius},
                    {"lower_end_height", c.bottom_height - 0.005, c.rim_height}};
        if (tilt > c.max_tilt)
          m << "tilted " << tilt * kRadToDeg << " deg from vertical (max " << c.max_tilt * kRadToDeg << "); ";
        if (lower.head<2>().norm() > c.opening_radius)
          m << "lower end " << lower.head<2>().norm() << " m from the container axis (opening radius "
            << c.opening_radius << "); ";
        if (lower.z() < c.bottom_height - 0.005 || lower.z() > c.rim_height)
          m << "lower end at height " << lower.z() << " m (opening spans " << c.bottom_height << ".." << c.rim_height
            << "); ";
        break;
      }
      case ConditionKind::inside_region: {
        double worst = -1;
        Eigen::Vector3d worst_local = Eigen::Vector3d::Zero();
        for (const Eigen::Vector3d& p : c.points) {
          const Eigen::Vector3d local = frame.inverse() * (obj * p);
          const double out = outside_box(local, c.box_min, c.box_max);
          if (out > worst) worst = out, worst_local = local;
        }
        r.measured = {{"outside", worst},
                      {"worst_x", worst_local.x()},
                      {"worst_y", worst_local.y()},
                      {"worst_z", worst_local.z()}};
        r.limits = {{"outside", -INFINITY, 0.0}};
        if (worst > 0)
          m << "a point is " << worst << " m outside the region (at " << vec_text(worst_local) << " in "
            << s.task.objects[c.frame].name << "'s frame; region " << vec_text(c.box_min) << ".." << vec_text(c.box_max)
            << "); ";
        break;
      }
      case ConditionKind::not_disturbed:
        r.measured = {{"displacement", mon.displacement},
                      {"rotation_deg", mon.rotation * kRadToDeg},
                      {"contact_force", mon.force},
                      {"contact_force_time_s", mon.force_time}};
        r.limits = {{"displacement", -INFINITY, c.max_displacement},
                    {"rotation_deg", -INFINITY, c.max_rotation * kRadToDeg},
                    {"contact_force", -INFINITY, c.max_contact_force}};
        if (mon.displacement > c.max_displacement)
          m << "moved " << mon.displacement << " m (max " << c.max_displacement << "); ";
        if (mon.rotation > c.max_rotation)
          m << "turned " << mon.rotation * kRadToDeg << " deg (max " << c.max_rotation * kRadToDeg << "); ";
        if (mon.force > c.max_contact_force)
          m << "the arm pushed them with " << mon.force << " N (max " << c.max_contact_force << ") at "
            << mon.force_time << " s, " << mon.force_pair << "; ";
        break;
      case ConditionKind::particles_in: {
        int in = 0;
        for (int b : mon.bodies)
          in += outside_box(frame.inverse() * body_pose(s.d, b).position, c.box_min, c.box_max) == 0;
        const double fraction = double(in) / double(mon.bodies.size());
        r.measured = {{"fraction", fraction}, {"inside", in}, {"particles", double(mon.bodies.size())}};
        r.limits = {{"fraction", c.min_fraction, INFINITY}};
        if (fraction < c.min_fraction)
          m << in << " of " << mon.bodies.size() << " particles inside (" << fraction << ", min " << c.min_fraction
            << "); ";
        break;
      }
      case ConditionKind::aligned: {
        const Eigen::Vector3d& u = c.line_direction;
        double worst = 0;
        for (const Eigen::Vector3d& p : c.points) {
          const Eigen::Vector3d v = frame.inverse() * (obj * p) - c.line_point;
          worst = std::max(worst, (v - v.dot(u) * u).norm());
        }
        const Eigen::Vector3d dir =
            (frame.inverse().orientation * (obj.orientation * (c.points.back() - c.points.front()))).normalized();
        const double angle = std::acos(std::clamp(std::abs(dir.dot(u)), 0.0, 1.0));
        r.measured = {{"distance", worst}, {"angle_deg", angle * kRadToDeg}};
        r.limits = {{"distance", -INFINITY, c.max_distance}, {"angle_deg", -INFINITY, c.max_angle * kRadToDeg}};
        if (worst > c.max_distance)
          m << "a point lies " << worst << " m from the line (max " << c.max_distance << "); ";
        if (angle > c.max_angle)
          m << "at " << angle * kRadToDeg << " deg to the line (max " << c.max_angle * kRadToDeg << "); ";
        break;
      }
      case ConditionKind::no_self_collision:
        r.measured = {{"depth", mon.depth},
                      {"contact_time_s", mon.contact_time},
                      {"contact_steps", double(mon.contacts)},
                      {"depth_time_s", mon.force_time}};
        r.limits = {{"contact_steps", -INFINITY, 0.0}};
        if (mon.contacts > 0)
          m << "the arms overlapped for " << mon.contact_time << " s, deepest " << mon.depth << " m at "
            << mon.force_time << " s (" << mon.force_pair << "); ";
        break;
      case ConditionKind::cloth_coverage: {
        const double area = s.cloth_area(c.cloth), area0 = s.cloth_area0[std::size_t(c.cloth)];
        const double fraction = area / area0;
        int held = 0;
        for (const Impl::Arm& a : s.arms)
          held += s.node_of(a.held) >= 0 && s.cloth_nodes[std::size_t(s.node_of(a.held))].cloth == c.cloth;
        r.measured = {{"fraction", fraction}, {"area_m2", area}, {"reset_area_m2", area0}, {"held", double(held)}};
        r.limits = {{"fraction", -INFINITY, c.max_fraction}, {"held", -INFINITY, 0.0}};
        if (fraction > c.max_fraction)
          m << "covers " << area << " m2, " << fraction << " of the " << area0 << " m2 at reset (max " << c.max_fraction
            << "); ";
        if (held > 0) m << "still held by " << held << " gripper(s); ";
        break;
      }
      case ConditionKind::held_near: {
        const int held = s.arms[std::size_t(c.arm)].held;
        const bool right_node = held >= 0 && s.body_of(held) == mon.bodies[0];
        const double distance =
            (body_pose(s.d, mon.bodies[0]).position - body_pose(s.d, mon.bodies[1]).position).norm();
        r.measured = {{"held", right_node ? 1.0 : 0.0}, {"distance", distance}};
        r.limits = {{"held", 1.0, INFINITY}, {"distance", -INFINITY, c.max_distance}};
        if (!right_node) {
          const char* what = held >= 0 ? mj_id2name(s.m(), mjOBJ_BODY, s.body_of(held)) : nullptr;
          m << "the " << s.task.arms[std::size_t(c.arm)].prefix << " arm holds "
            << (held < 0 ? std::string("nothing")
                : what   ? std::string(what)
                         : std::string("another body"))
            << ", not " << c.body << "; ";
        }
        if (distance > c.max_distance)
          m << c.body << " lies " << distance << " m from " << c.near << " (max " << c.max_distance << "); ";
        break;
      }
      case ConditionKind::upright:
        r.measured = {{"max_tilt_deg", mon.tilt * kRadToDeg}};
        r.limits = {{"max_tilt_deg", -INFINITY, c.max_tilt * kRadToDeg}};
        if (mon.tilt > c.max_tilt)
          m << "tilted up to " << mon.tilt * kRadToDeg << " deg (max " << c.max_tilt * kRadToDeg << ")"
            << (c.frame >= 0 ? " away from " + s.task.objects[c.frame].name : std::string()) << "; ";
        break;
    }
    if (c.released && c.object >= 0) {
      r.measured.emplace_back("held", is_grasping(c.object) ? 1.0 : 0.0);
      r.limits.push_back({"held", -INFINITY, 0.0});
      if (is_grasping(c.object)) m << "still held; ";
    }
    std::string failed = m.str();
    r.passed = failed.empty();
    if (!r.passed) {
      failed.resize(failed.size() - 2);
      r.message = c.name + " (" + r.kind + "): " + failed;
      report.message += (report.message.empty() ? "" : "; ") + r.message;
    }
    report.conditions.push_back(std::move(r));
  }
  report.success = report.message.empty();
  return report;
}

}  // namespace rekep::sim
