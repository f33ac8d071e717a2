rekep_add_test(test_config SOURCES test_config.cpp DEPS rekep::config yaml-cpp)
