find_package(ZLIB REQUIRED)
rekep_add_part(solve
  SOURCES optimize.cpp terms.cpp pose_box.cpp subgoal.cpp path.cpp lang_constraint.cpp problem_files.cpp
  DEPS rekep::math rekep::scene rekep::lang Eigen3::Eigen NLopt::nlopt_cxx nlohmann_json::nlohmann_json ZLIB::ZLIB)
