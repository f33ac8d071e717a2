# One GoogleTest executable a part (rekep_add_test in cmake/RekepPart.cmake). Default `ctest` runs the `unit`
# and `integration` labels; long runs carry the label `long` and are excluded by `ctest -LE long`.
foreach(part IN LISTS REKEP_PARTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND TARGET rekep_${part})
    add_subdirectory(${part})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt AND REKEP_BUILD_APPS)
  add_subdirectory(apps)
endif()
# The Python module (python/) and the installed package's examples (examples/).
if(TARGET rekep_python AND REKEP_BUILD_APPS)
  add_subdirectory(python)
endif()
# Install into a temporary prefix, build examples/ against it with find_package(rekep), run the C++ and Python
# examples (scripts/check_install.sh). Needs everything built: it installs the build tree.
if(TARGET rekep_python AND REKEP_BUILD_APPS)
  add_test(NAME install_examples COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_install.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(install_examples PROPERTIES LABELS integration TIMEOUT 900 RUN_SERIAL ON)
endif()

# The code follows .clang-format: the C++ sources of every folder, checked by clang-format-14 (scripts/packages.txt)
# without changing them. A missing clang-format-14 fails the test with a message instead of skipping it.
file(GLOB_RECURSE REKEP_FORMATTED_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/*.cpp ${PROJECT_SOURCE_DIR}/src/*.hpp ${PROJECT_SOURCE_DIR}/tests/*.cpp
     ${PROJECT_SOURCE_DIR}/tests/*.hpp ${PROJECT_SOURCE_DIR}/fuzz/*.cpp ${PROJECT_SOURCE_DIR}/python/src/*.cpp
     ${PROJECT_SOURCE_DIR}/python/src/*.hpp ${PROJECT_SOURCE_DIR}/examples/*.cpp)
find_program(REKEP_CLANG_FORMAT NAMES clang-format-14)
if(REKEP_CLANG_FORMAT)
  add_test(NAME format COMMAND ${REKEP_CLANG_FORMAT} --dry-run -Werror --style=file ${REKEP_FORMATTED_SOURCES})
else()
  add_test(NAME format COMMAND ${CMAKE_COMMAND} -E echo "format: clang-format-14 is not installed (scripts/setup.sh installs it)")
  set_tests_properties(format PROPERTIES FAIL_REGULAR_EXPRESSION "not installed")
endif()
set_tests_properties(format PROPERTIES LABELS unit WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
