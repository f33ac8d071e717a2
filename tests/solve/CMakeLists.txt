rekep_add_test(test_solve
  SOURCES test_optimize.cpp test_subgoal.cpp test_bimanual.cpp test_path.cpp test_spline.cpp test_problems.cpp
  DEPS rekep::solve rekep::scene rekep::math rekep::lang rekep::robot nlohmann_json::nlohmann_json)
