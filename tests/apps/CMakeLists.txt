# End-to-end: the closed loop on the pen task in simulation (each test a whole run: tens of seconds).
rekep_add_test(test_closed_loop SOURCES test_closed_loop.cpp DEPS rekep_trial LABELS integration)

# `rekep config --task`: runs the built program (tests/vlm/cli.hpp's fixture).
rekep_add_test(test_config_cli SOURCES test_config_cli.cpp DEPS yaml-cpp)
add_dependencies(test_config_cli rekep)
target_include_directories(test_config_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests/vlm)
target_compile_definitions(test_config_cli PRIVATE REKEP_EXE="$<TARGET_FILE:rekep>")
