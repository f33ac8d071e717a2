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
