# The third-party packages the rekep libraries link (their exported targets name them), from Debian 12's
# packages. Read twice: by the build (cmake/RekepDeps.cmake, with rekep_find_dependency = find_package REQUIRED)
# and by an installed rekepConfig.cmake (rekep_find_dependency = find_dependency, so a missing one makes
# find_package(rekep) fail naming it). Recipes and pitfalls: docs/toolchain.md.

rekep_find_dependency(Eigen3 3.4 NO_MODULE)
rekep_find_dependency(nlohmann_json 3.10)
rekep_find_dependency(yaml-cpp)            # 0.7: target is plain `yaml-cpp`
rekep_find_dependency(Threads)
rekep_find_dependency(ZLIB)
rekep_find_dependency(tinyxml2)
rekep_find_dependency(CURL)
rekep_find_dependency(OpenSSL COMPONENTS Crypto)

# NLopt: the C++ build (NLopt::nlopt_cxx); plain find_package(NLopt) gives the C build.
rekep_find_dependency(NLopt NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)

# MuJoCo 2.2.2: Debian's target lists /usr/include/libqhull_r as an include dir; libqhull-dev provides it.
rekep_find_dependency(mujoco)
if(NOT EXISTS /usr/include/libqhull_r)
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)
endif()
rekep_find_dependency(OpenGL COMPONENTS EGL)

# OpenCV per module: Debian ships the CMake config only in the libopencv-dev meta package, so import by hand
# (targets opencv_<module>, the names OpenCV's own config gives them).
set(REKEP_CV_MODULES core imgproc imgcodecs videoio dnn)
find_package(OpenCV 4 QUIET COMPONENTS ${REKEP_CV_MODULES})
if(NOT OpenCV_FOUND)
  set(OpenCV_LIBS "")
  find_path(REKEP_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
  foreach(m IN LISTS REKEP_CV_MODULES)
    find_library(REKEP_OPENCV_${m}_LIBRARY opencv_${m})
    if(NOT REKEP_OPENCV_INCLUDE_DIR OR NOT REKEP_OPENCV_${m}_LIBRARY)
      set(REKEP_MISSING_DEPENDENCY "OpenCV module ${m} (Debian: libopencv-${m}-dev)")
      break()
    endif()
    if(NOT TARGET opencv_${m})
      add_library(opencv_${m} SHARED IMPORTED)
      set_target_properties(opencv_${m} PROPERTIES IMPORTED_LOCATION ${REKEP_OPENCV_${m}_LIBRARY}
                            INTERFACE_INCLUDE_DIRECTORIES ${REKEP_OPENCV_INCLUDE_DIR})
    endif()
    list(APPEND OpenCV_LIBS opencv_${m})
  endforeach()
endif()
