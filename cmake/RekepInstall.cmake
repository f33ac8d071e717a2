# What `cmake --install` puts under the prefix (docs/cmake.md), beside what each part installs itself (its
# library and headers: cmake/RekepPart.cmake; data: src/robot, src/runner, src/vlm; the executable: src/apps):
#   lib/cmake/rekep/{rekepConfig,rekepConfigVersion,rekepTargets,rekepDependencies}.cmake
# and the Debian packages of `cpack -G DEB` (components runtime → rekep, dev → rekep-dev).
include(CMakePackageConfigHelpers)
set(REKEP_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/rekep)
set(REKEP_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/rekep)

install(EXPORT rekepTargets NAMESPACE rekep:: DESTINATION ${REKEP_INSTALL_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/rekepConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/rekepConfig.cmake
                              INSTALL_DESTINATION ${REKEP_INSTALL_CMAKE_DIR}
                              PATH_VARS REKEP_INSTALL_DATA_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rekepConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rekepConfig.cmake ${PROJECT_BINARY_DIR}/rekepConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/rekepDependencies.cmake
        DESTINATION ${REKEP_INSTALL_CMAKE_DIR} COMPONENT dev)

# cpack -G DEB (run in the build folder): rekep (the executable, the data, the Python module) and rekep-dev
# (headers, static libraries, CMake files). rekep's dependencies are the shared libraries the executable and
# the module load (dpkg-shlibdeps) plus the Python it is imported by; rekep-dev's the -dev packages the
# headers and exported targets need (cmake/rekepDependencies.cmake).
set(CPACK_PACKAGE_NAME rekep)
set(CPACK_PACKAGE_VENDOR "rekep")
set(CPACK_PACKAGE_CONTACT "rekep maintainers <rekep@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "ReKep (Relational Keypoint Constraints): constraint language, solvers, simulator")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME rekep)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME rekep-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "rekep (= ${PROJECT_VERSION}), libeigen3-dev, nlohmann-json3-dev, libyaml-cpp-dev, zlib1g-dev, libtinyxml2-dev, \
libcurl4-openssl-dev, libssl-dev, libnlopt-cxx-dev, libmujoco-dev, libqhull-dev, libegl-dev, libopencv-core-dev, \
libopencv-imgproc-dev, libopencv-imgcodecs-dev, libopencv-videoio-dev, libopencv-dnn-dev")
include(CPack)
