# The Python module `rekep` (docs/python.md): the package python/rekep/ (pure Python) with its extension
# rekep._core (pybind11), laid out in the build tree as <build>/python/rekep/ so that PYTHONPATH=<build>/python
# imports it, and installed into REKEP_PYTHON_INSTALL_DIR/rekep. Debian 12: pybind11-dev 2.10.3 and
# python3-numpy for /usr/bin/python3 (docs/toolchain.md §10); without pybind11 the module is skipped.
if(NOT Python_EXECUTABLE AND Python3_EXECUTABLE)
  set(Python_EXECUTABLE ${Python3_EXECUTABLE})  # one pin for both FindPython spellings (/usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.11 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "rekep Python module: skipped (needs pybind11-dev and python3-dev for ${Python_EXECUTABLE})")
  return()
endif()
message(STATUS "rekep Python module: for ${Python_EXECUTABLE} (Python ${Python_VERSION})")

# Debian's layout: /usr/lib/python3/dist-packages is on /usr/bin/python3's path (the .deb installs there); for
# another prefix, PYTHONPATH=<prefix>/lib/python3/dist-packages.
set(REKEP_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "Python package folder, relative to the prefix")
set(pkg ${CMAKE_CURRENT_BINARY_DIR}/rekep)

pybind11_add_module(rekep_python MODULE src/module.cpp src/bind_lang.cpp src/bind_solve.cpp src/bind_sim.cpp)
target_link_libraries(rekep_python PRIVATE rekep::runner rekep::solve rekep::lang rekep::robot rekep::config)
target_include_directories(rekep_python PRIVATE src)
# The package's data relative to its own folder (robot/data_path.hpp's added root): <prefix>/share/rekep.
file(RELATIVE_PATH data_relative /${REKEP_PYTHON_INSTALL_DIR}/rekep /${CMAKE_INSTALL_DATADIR}/rekep)
target_compile_definitions(rekep_python PRIVATE REKEP_VERSION="${PROJECT_VERSION}"
                           REKEP_PY_DATA_RELATIVE="${data_relative}")
set_target_properties(rekep_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${pkg})
rekep_warnings(rekep_python)

set(REKEP_PY_FILES __init__.py reference.py)
foreach(f IN LISTS REKEP_PY_FILES)
  configure_file(rekep/${f} ${pkg}/${f} COPYONLY)
  list(APPEND py_sources ${CMAKE_CURRENT_SOURCE_DIR}/rekep/${f})
endforeach()
install(TARGETS rekep_python LIBRARY DESTINATION ${REKEP_PYTHON_INSTALL_DIR}/rekep COMPONENT runtime)
install(FILES ${py_sources} DESTINATION ${REKEP_PYTHON_INSTALL_DIR}/rekep COMPONENT runtime)
set(REKEP_PYTHON_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(REKEP_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)  # the interpreter the module is for (tests/python)
