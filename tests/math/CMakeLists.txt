rekep_add_test(test_math SOURCES test_pose.cpp DEPS rekep::math)
