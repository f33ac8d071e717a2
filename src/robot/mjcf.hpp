// The Panda's MJCF (models/panda/arm.xml) placed into scenes: one or two arms, each with a name prefix and a
// base pose, composed with the scene's own MJCF text, and loading with errors that name the file.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "math/pose.hpp"

struct mjModel_;  // MuJoCo's mjModel; include <mujoco/mujoco.h> where its fields are used

namespace rekep::robot {

// A model that cannot be read, parsed or compiled. The message names the file (or text source) and carries
// MuJoCo's or the XML parser's own text (with its line number).
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One arm in a scene.
struct ArmPlacement {
  std::string prefix;                        // prepended to every name of the arm: "" (single arm), "left_", "right_"
  math::Pose base = math::Pose::identity();  // world pose of the arm's base (link0), metres
};

// Path of models/panda/arm.xml in the first data root holding it (robot/data_path.hpp: $REKEP_DATA_DIR, …,
// <prefix>/share/rekep, the source tree). Throws std::invalid_argument listing the places searched.
std::string panda_arm_file();

// The paper's stationary dual-arm platform: two Pandas on the x axis facing each other across a table centred at
// the world origin, bases `separation` m apart at height `base_height` m: "left_" at x = −separation/2 facing +x,
// "right_" at x = +separation/2 facing −x.
std::vector<ArmPlacement> dual_arm_placements(double separation = 1.1, double base_height = 0.0);

// `scene_xml` (a whole <mujoco> document, `scene_source` names it in errors) with the arms added: the arm's
// defaults once, then per arm its bodies (link0 at the placement), tendon, equality, actuators and custom data,
// every name prefixed. The scene's <compiler> gets angle="radian" autolimits="true" (a scene asking for degrees is
// an error). Throws ModelError.
std::string compose_mjcf(const std::string& scene_xml, const std::string& scene_source,
                         const std::vector<ArmPlacement>& arms, const std::string& arm_file = panda_arm_file());
// What of the arm a composed model keeps.
enum class ArmDetail {
  full,       // everything: geometry, hand, fingers, tendon, servos
  kinematic,  // link0..link7 with their joints, inertias and sites only (no geoms, hand, fingers or actuators):
              // the fast model of FK and IK
};
// The arms alone in an empty world.
std::string arms_mjcf(const std::vector<ArmPlacement>& arms, const std::string& arm_file = panda_arm_file(),
                      ArmDetail detail = ArmDetail::full);

struct ModelDeleter {
  void operator()(mjModel_* m) const;
};
using ModelPtr = std::unique_ptr<mjModel_, ModelDeleter>;

// Compile MJCF text. `source` names it in errors and is the path relative files (meshes, includes) resolve against.
ModelPtr load_mjcf(const std::string& xml, const std::string& source);
// Compile an MJCF file; a missing or malformed file throws ModelError naming `path`.
ModelPtr load_mjcf_file(const std::string& path);

// Names of one arm's elements in a composed model (prefix + the names in arm.xml).
struct ArmNames {
  explicit ArmNames(const std::string& prefix);
  std::string joint(int i) const;     // i = 1..7: the arm's hinges
  std::string actuator(int i) const;  // i = 1..7: their position servos (ctrl = target angle, rad)
  std::string gripper;                // position servo on the opening (ctrl = target opening, 0..0.08 m)
  std::string opening;                // tendon: finger_joint1 + finger_joint2 (m)
  std::string finger_joint[2];        // slide joints, 0..0.04 m each
  std::string finger_body[2];
  std::string hand;            // hand body (flange + 0 m, rotated −45° about the flange z)
  std::string ee;              // end-effector site: fingertip centre, +x approach, +y closing axis
  std::string flange;          // site on link7 at the flange
  std::string base;            // link0
  std::string velocity_limit;  // custom numeric, 7 values (rad/s)
 private:
  std::string prefix_;
};

}  // namespace rekep::robot
