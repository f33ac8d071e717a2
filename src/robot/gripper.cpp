#include "robot/gripper.hpp"

#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include "math/pose.hpp"

namespace rekep::robot {

namespace {

using math::Vec3;

int count(double length, double spacing) { return std::max(1, static_cast<int>(std::ceil(length / spacing))); }

// Cell centres of a grid over [−a, a] × [−b, b].
template <class F>
void grid(double a, double b, double spacing, F&& emit) {
  const int nu = count(2 * a, spacing), nv = count(2 * b, spacing);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) emit(-a + (i + 0.5) * 2 * a / nu, -b + (j + 0.5) * 2 * b / nv);
}

// Surface points of a primitive in its own frame (MuJoCo's size conventions).
std::vector<Vec3> sample_surface(int type, const double* size, double spacing) {
  std::vector<Vec3> out;
  if (type == mjGEOM_BOX) {
    const Vec3 h(size[0], size[1], size[2]);
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (double side : {-1.0, 1.0})
        grid(h[u], h[v], spacing, [&](double a, double b) {
          Vec3 p;
          p[axis] = side * h[axis];
          p[u] = a;
          p[v] = b;
          out.push_back(p);
        });
    }
  } else if (type == mjGEOM_CYLINDER || type == mjGEOM_CAPSULE) {
    const double r = size[0], h = size[1];
    const int around = std::max(6, count(2 * M_PI * r, spacing));
    const int along = count(2 * h, spacing);
    for (int k = 0; k < along; ++k)
      for (int i = 0; i < around; ++i) {
        const double t = 2 * M_PI * i / around;
        out.emplace_back(r * std::cos(t), r * std::sin(t), -h + (k + 0.5) * 2 * h / along);
      }
    for (double side : {-1.0, 1.0}) {
      if (type == mjGEOM_CYLINDER) {  // flat caps: the centre and one ring at half radius
        out.emplace_back(0, 0, side * h);
        for (int i = 0; i < around / 2; ++i) {
          const double t = 4 * M_PI * i / around;
          out.emplace_back(0.5 * r * std::cos(t), 0.5 * r * std::sin(t), side * h);
        }
      } else {  // hemispherical caps: one ring at 45° and the pole
        out.emplace_back(0, 0, side * (h + r));
        for (int i = 0; i < around; ++i) {
          const double t = 2 * M_PI * i / around, c = r * M_SQRT1_2;
          out.emplace_back(c * std::cos(t), c * std::sin(t), side * (h + c));
        }
      }
    }
  } else if (type == mjGEOM_SPHERE) {
    const int rings = std::max(2, count(M_PI * size[0], spacing));
    for (int k = 0; k <= rings; ++k) {
      const double phi = M_PI * k / rings;
      const int around = std::max(1, count(2 * M_PI * size[0] * std::sin(phi), spacing));
      for (int i = 0; i < around; ++i) {
        const double t = 2 * M_PI * i / around;
        out.emplace_back(size[0] * std::sin(phi) * std::cos(t), size[0] * std::sin(phi) * std::sin(t),
                         size[0] * std::cos(phi));
      }
    }
  }
  return out;
}

bool in_subtree(const mjModel* m, int body, int root) {
  for (; body > 0; body = m->body_parentid[body])
    if (body == root) return true;
  return body == root;
}

}  // namespace

GripperPoints gripper_collision_points(double opening, double spacing, const std::string& arm_file) {
  if (!(opening >= 0.0 && opening <= 0.08))
    throw std::invalid_argument("gripper_collision_points: opening " + std::to_string(opening) +
                                " m outside 0..0.08 m");
  if (!(spacing > 0.0))
    throw std::invalid_argument("gripper_collision_points: spacing " + std::to_string(spacing) + " m must be > 0");
  const ModelPtr model = load_mjcf(arms_mjcf({ArmPlacement{}}, arm_file), arm_file);
  const mjModel* m = model.get();
  const ArmNames names("");
  const int hand = mj_name2id(m, mjOBJ_BODY, names.hand.c_str());
  const int ee = mj_name2id(m, mjOBJ_SITE, names.ee.c_str());
  if (hand < 0 || ee < 0) throw ModelError(arm_file + ": the arm has no \"hand\" body or \"ee\" site");
  const std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  for (const std::string& f : names.finger_joint) {
    const int j = mj_name2id(m, mjOBJ_JOINT, f.c_str());
    if (j < 0) throw ModelError(arm_file + ": the arm has no joint \"" + f + "\"");
    d->qpos[m->jnt_qposadr[j]] = opening / 2;
  }
  mj_kinematics(m, d.get());
  const auto pose = [](const mjtNum* xpos, const mjtNum* xmat) {
    math::Pose p;
    p.position = Eigen::Map<const Vec3>(xpos);
    p.orientation = math::Quat(math::Mat3(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat)));
    return p;
  };
  const math::Pose world_to_ee = pose(d->site_xpos + 3 * ee, d->site_xmat + 9 * ee).inverse();
  std::vector<Vec3> pts;
  std::vector<int> ids;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!in_subtree(m, m->geom_bodyid[g], hand) || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) continue;
    const math::Pose geom_to_ee = world_to_ee * pose(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g);
    for (const Vec3& p : sample_surface(m->geom_type[g], m->geom_size + 3 * g, spacing)) {
      pts.push_back(geom_to_ee * p);
      ids.push_back(g);
    }
  }
  GripperPoints out;
  out.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  out.geom.resize(static_cast<Eigen::Index>(ids.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    out.points.col(static_cast<Eigen::Index>(i)) = pts[i];
    out.geom[static_cast<Eigen::Index>(i)] = ids[i];
  }
  return out;
}

}  // namespace rekep::robot
