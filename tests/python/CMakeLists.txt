# The Python module's pytest tests (Debian's python3-pytest for /usr/bin/python3), against the build tree's
# module (PYTHONPATH=<build>/python) and executable (REKEP_EXE: the bench the solves are compared with).
execute_process(COMMAND ${REKEP_PYTHON_EXECUTABLE} -c "import pytest" RESULT_VARIABLE no_pytest OUTPUT_QUIET ERROR_QUIET)
if(no_pytest)
  message(STATUS "Python module tests: skipped (no pytest for ${REKEP_PYTHON_EXECUTABLE}; Debian: python3-pytest)")
  return()
endif()
add_test(NAME python_module
         COMMAND ${REKEP_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_module PROPERTIES LABELS integration TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${REKEP_PYTHON_BUILD_DIR};REKEP_EXE=$<TARGET_FILE:rekep>;REKEP_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data;PYTHONDONTWRITEBYTECODE=1")
