add_executable(rekep
  main.cpp
  cmd_config.cpp
  cmd_bench.cpp
  bench_math.cpp)
target_link_libraries(rekep PRIVATE rekep::math rekep::config CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(rekep PRIVATE REKEP_VERSION="${PROJECT_VERSION}")
rekep_warnings(rekep)
