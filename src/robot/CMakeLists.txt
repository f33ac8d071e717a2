# The robot: Panda MJCF composition and loading, kinematics through MuJoCo, IK, gripper collision points.
find_package(tinyxml2 REQUIRED)
rekep_add_part(robot
  SOURCES mjcf.cpp kinematics.cpp panda_closed_form.cpp panda_ik.cpp gripper.cpp
  DEPS rekep::math Eigen3::Eigen mujoco::mujoco tinyxml2::tinyxml2)
target_compile_definitions(rekep_robot PRIVATE REKEP_MODEL_DIR="${PROJECT_SOURCE_DIR}/models")
