# End-to-end: the closed loop on the pen task in simulation (each test a whole run: tens of seconds).
rekep_add_test(test_closed_loop SOURCES test_closed_loop.cpp DEPS rekep_trial LABELS integration)

# Tests that run the built `rekep` (tests/vlm/cli.hpp's fixture): its path as REKEP_EXE, built first.
function(rekep_add_cli_test name)
  rekep_add_test(${name} ${ARGN})
  add_dependencies(${name} rekep)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/vlm)
  target_compile_definitions(${name} PRIVATE REKEP_EXE="$<TARGET_FILE:rekep>")
endfunction()

# `rekep config --task`.
rekep_add_cli_test(test_config_cli SOURCES test_config_cli.cpp DEPS yaml-cpp)
# `rekep bench solve --seeds`: the pen problems' solves at two annealing seeds (seconds).
rekep_add_cli_test(test_bench_cli SOURCES test_bench_cli.cpp DEPS nlohmann_json::nlohmann_json)
# `rekep eval --shard` and `--merge`: two closed-loop trials in their own processes (seconds).
rekep_add_cli_test(test_eval_cli SOURCES test_eval_cli.cpp DEPS nlohmann_json::nlohmann_json LABELS integration)
# The release descent in one run of a variant pen program (seconds).
rekep_add_cli_test(test_release_cli SOURCES test_release_cli.cpp DEPS nlohmann_json::nlohmann_json LABELS integration)
# Every variant pen program of tests/data/programs/pen by `rekep eval` over 10 seeds (minutes).
rekep_add_cli_test(test_pen_programs SOURCES test_pen_programs.cpp DEPS nlohmann_json::nlohmann_json LABELS long)
