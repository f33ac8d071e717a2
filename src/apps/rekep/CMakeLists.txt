# One closed-loop run of a task in simulation (trial.cpp): shared by `rekep run`, `rekep eval` and the tests.
add_library(rekep_trial STATIC trial.cpp)
target_include_directories(rekep_trial PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rekep_trial PUBLIC rekep::agent rekep::sim rekep::perception rekep::vlm rekep::lang rekep::robot rekep::config)
target_compile_definitions(rekep_trial PRIVATE REKEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rekep_warnings(rekep_trial)

add_executable(rekep
  main.cpp
  cmd_config.cpp
  cmd_bench.cpp
  cmd_check.cpp
  cmd_run.cpp
  cmd_eval.cpp
  cmd_query.cpp
  cmd_propose.cpp
  bench_math.cpp
  bench_lang.cpp
  bench_ik.cpp
  bench_solve.cpp
  bench_sim.cpp
  bench_perception.cpp)
target_link_libraries(rekep PRIVATE rekep_trial rekep::agent rekep::sim rekep::perception rekep::vlm rekep::math rekep::solve rekep::lang rekep::config rekep::robot CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(rekep PRIVATE REKEP_VERSION="${PROJECT_VERSION}")
# bench_solve: default problem folder (the project's copy in tests/data/solve/pen-problems)
target_compile_definitions(rekep PRIVATE REKEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rekep_warnings(rekep)
