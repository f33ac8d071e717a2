rekep_add_test(test_robot SOURCES test_mjcf.cpp test_kinematics.cpp test_ik.cpp test_closed_form.cpp test_gripper.cpp
  DEPS rekep::robot nlohmann_json::nlohmann_json)
