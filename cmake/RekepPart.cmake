# rekep_add_part(NAME SOURCES a.cpp b.cpp ... DEPS rekep::math Eigen3::Eigen ...)
# One static library a part, alias rekep::NAME, include root src/ (so `#include "math/pose.hpp"`). Installed
# (docs/cmake.md): the library in lib/, its headers in include/rekep/NAME/ (include root include/rekep, so the
# same #include lines work), the target exported as rekep::NAME in rekepTargets.cmake (component dev).
function(rekep_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(REKEP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(REKEP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

function(rekep_add_part name)
  cmake_parse_arguments(P "" "" "SOURCES;DEPS" ${ARGN})
  add_library(rekep_${name} STATIC ${P_SOURCES})
  add_library(rekep::${name} ALIAS rekep_${name})
  target_include_directories(rekep_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rekep>)
  target_link_libraries(rekep_${name} PUBLIC ${P_DEPS})
  set_target_properties(rekep_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  rekep_warnings(rekep_${name})
  install(TARGETS rekep_${name} EXPORT rekepTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rekep/${name}
          COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
endfunction()

# rekep_add_test(NAME SOURCES ... DEPS ... [LABELS long])
# One GoogleTest executable; each TEST becomes a ctest entry. Label `long` keeps a test out of the default set.
function(rekep_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE REKEP_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                             REKEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  rekep_warnings(${name})
  set(labels unit)
  if(T_LABELS)
    set(labels ${T_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()
