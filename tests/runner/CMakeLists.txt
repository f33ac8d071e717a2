# The runner part: where tasks are found at run time, and the arms' IK of a run built from its configuration.
rekep_add_test(test_runner SOURCES test_data_path.cpp test_world.cpp test_keypoints.cpp DEPS rekep::runner nlohmann_json::nlohmann_json)
