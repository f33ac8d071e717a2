rekep_add_test(test_sim
  SOURCES test_task.cpp test_conditions.cpp test_env.cpp test_render.cpp test_perceived.cpp test_cloth.cpp
          test_release.cpp
  DEPS rekep::sim rekep::agent)
