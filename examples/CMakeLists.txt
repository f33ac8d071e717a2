# The C++ examples: a project of its own, built against an installed rekep (docs/cmake.md):
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
cmake_minimum_required(VERSION 3.25)
project(rekep_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(rekep 0.1 CONFIG REQUIRED)

add_executable(check_program cpp/check_program.cpp)
target_link_libraries(check_program PRIVATE rekep::lang rekep::solve rekep::robot)
add_executable(solve_subgoal cpp/solve_subgoal.cpp)
target_link_libraries(solve_subgoal PRIVATE rekep::solve rekep::robot)
add_executable(other_robot cpp/other_robot.cpp)
target_link_libraries(other_robot PRIVATE rekep::agent)
