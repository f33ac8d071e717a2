rekep_add_test(test_scene SOURCES test_esdf.cpp test_primitive.cpp DEPS rekep::scene)
