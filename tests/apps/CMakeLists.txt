# End-to-end: the closed loop on the pen task in simulation (each test a whole run: tens of seconds).
rekep_add_test(test_closed_loop SOURCES test_closed_loop.cpp DEPS rekep::runner LABELS integration)
# End-to-end: one seeded trial of each A.4.1 task under tasks/ (each tens of seconds).
rekep_add_test(test_tasks SOURCES test_tasks.cpp DEPS rekep::runner LABELS integration)
# The pen task from cameras alone (configs/vision.yaml): one trial, success and the tracker's error bound.
rekep_add_test(test_vision_loop SOURCES test_vision_loop.cpp DEPS rekep::runner LABELS integration)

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
# `rekep run --config` / `rekep config` with a setting out of range, `rekep check -k` with an empty keypoint slice.
rekep_add_cli_test(test_range_checks_cli SOURCES test_range_checks_cli.cpp)
# The release descent in one run of a variant pen program (seconds).
rekep_add_cli_test(test_release_cli SOURCES test_release_cli.cpp DEPS nlohmann_json::nlohmann_json LABELS integration)
# Every variant pen program of tests/data/programs/pen by `rekep eval` over 10 seeds (minutes).
rekep_add_cli_test(test_pen_programs SOURCES test_pen_programs.cpp DEPS nlohmann_json::nlohmann_json LABELS long)
# The stow_book task's program and each of tests/data/programs/stow_book by `rekep eval` over 10 seeds (minutes).
rekep_add_cli_test(test_stow_book SOURCES test_stow_book.cpp DEPS nlohmann_json::nlohmann_json LABELS long)
