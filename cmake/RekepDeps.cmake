# Every third-party dependency is found here, from Debian 12's packages (scripts/packages.txt installs them).
# Recipes and pitfalls measured on this machine kind: docs/toolchain.md.

# What the libraries link: the same file an installed rekepConfig.cmake reads (cmake/rekepDependencies.cmake).
macro(rekep_find_dependency)
  find_package(${ARGN} REQUIRED)
endmacro()
include(${CMAKE_CURRENT_LIST_DIR}/rekepDependencies.cmake)
if(REKEP_MISSING_DEPENDENCY)
  message(FATAL_ERROR "not found: ${REKEP_MISSING_DEPENDENCY}")
endif()

# The build's own: the command line, the tests.
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

find_package(Python3 COMPONENTS Interpreter)   # /usr/bin/python3 is pinned by scripts/setup.sh
