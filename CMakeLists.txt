cmake_minimum_required(VERSION 3.25)
project(rekep VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(REKEP_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(REKEP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(REKEP_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(REKEP_BUILD_APPS "Build the rekep command-line program" ON)
option(REKEP_BUILD_PYTHON "Build the Python module rekep (skipped with a message when pybind11 is missing)" ON)

include(GNUInstallDirs)
include(cmake/RekepDeps.cmake)
include(cmake/RekepPart.cmake)
include(CTest)

# The parts of docs/DESIGN.md, in dependency order. Each folder under src/ is one library target rekep::<part>.
set(REKEP_PARTS math config lang robot scene perception solve vlm sim agent runner report)
foreach(part IN LISTS REKEP_PARTS)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${part}/CMakeLists.txt)
    add_subdirectory(src/${part})
  endif()
endforeach()

if(REKEP_BUILD_APPS)
  add_subdirectory(src/apps/rekep)
endif()

if(REKEP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The installed package (docs/cmake.md): headers, libraries, rekepTargets.cmake + rekepConfig.cmake, the
# executable, the data under share/rekep, the Python module; and the Debian packages cpack -G DEB makes of it.
include(cmake/RekepInstall.cmake)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(REKEP_FUZZ)
  add_subdirectory(fuzz)
endif()
