add_executable(rekep
  main.cpp
  cmd_config.cpp
  cmd_bench.cpp
  cmd_check.cpp
  cmd_run.cpp
  cmd_eval.cpp
  cmd_query.cpp
  cmd_propose.cpp
  cmd_report.cpp
  bench_math.cpp
  bench_lang.cpp
  bench_ik.cpp
  bench_solve.cpp
  bench_sim.cpp
  bench_perception.cpp)
target_link_libraries(rekep PRIVATE rekep::runner rekep::report rekep::agent rekep::sim rekep::perception rekep::vlm rekep::math rekep::solve rekep::lang rekep::config rekep::robot CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(rekep PRIVATE REKEP_VERSION="${PROJECT_VERSION}")
# bench_solve: default problem folder (the project's copy in tests/data/solve/pen-problems)
target_compile_definitions(rekep PRIVATE REKEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rekep_warnings(rekep)
install(TARGETS rekep RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
