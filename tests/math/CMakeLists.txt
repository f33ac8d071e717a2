rekep_add_test(test_math SOURCES test_pose.cpp test_scipy_fixtures.cpp DEPS rekep::math nlohmann_json::nlohmann_json)
