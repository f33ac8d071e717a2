# The robot: Panda MJCF composition and loading, kinematics through MuJoCo, IK, gripper collision points; and
# where the project's data is found at run time (data_path.hpp).
find_package(tinyxml2 REQUIRED)
rekep_add_part(robot
  SOURCES data_path.cpp mjcf.cpp kinematics.cpp panda_closed_form.cpp panda_ik.cpp gripper.cpp
  DEPS rekep::math Eigen3::Eigen mujoco::mujoco tinyxml2::tinyxml2)
# The last data root (data_path.hpp): the source tree, for a build tree that is not installed. An installed
# build finds models/ in <prefix>/share/rekep (data_path.hpp's roots before it).
set_source_files_properties(data_path.cpp PROPERTIES COMPILE_DEFINITIONS REKEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models DESTINATION ${CMAKE_INSTALL_DATADIR}/rekep COMPONENT runtime)
