rekep_add_test(test_scene SOURCES test_esdf.cpp DEPS rekep::scene)
