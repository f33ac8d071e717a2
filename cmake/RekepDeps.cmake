# Every third-party dependency is found here, from Debian 12's packages (scripts/packages.txt installs them).
# Recipes and pitfalls measured on this machine kind: docs/toolchain.md.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)            # 0.7: target is plain `yaml-cpp`
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

# NLopt: the C++ build (NLopt::nlopt_cxx); plain find_package(NLopt) gives the C build.
find_package(NLopt REQUIRED NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)

# MuJoCo 2.2.2: Debian's target lists /usr/include/libqhull_r as an include dir; libqhull-dev provides it.
find_package(mujoco REQUIRED)
if(NOT EXISTS /usr/include/libqhull_r)
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)
endif()
find_package(OpenGL REQUIRED COMPONENTS EGL)

# OpenCV per module: Debian ships the CMake config only in the libopencv-dev meta package, so import by hand.
set(REKEP_CV_MODULES core imgproc imgcodecs videoio dnn)
find_package(OpenCV 4 QUIET COMPONENTS ${REKEP_CV_MODULES})
if(NOT OpenCV_FOUND)
  find_path(REKEP_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_LIBS "")
  foreach(m IN LISTS REKEP_CV_MODULES)
    find_library(REKEP_OPENCV_${m}_LIBRARY opencv_${m} REQUIRED)
    add_library(opencv_${m} SHARED IMPORTED)
    set_target_properties(opencv_${m} PROPERTIES IMPORTED_LOCATION ${REKEP_OPENCV_${m}_LIBRARY}
                          INTERFACE_INCLUDE_DIRECTORIES ${REKEP_OPENCV_INCLUDE_DIR})
    list(APPEND OpenCV_LIBS opencv_${m})
  endforeach()
endif()

find_package(CURL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

find_package(Python3 COMPONENTS Interpreter)   # /usr/bin/python3 is pinned by scripts/setup.sh
