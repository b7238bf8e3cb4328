# tests/python: pytest files for the Python module (python/transeg), each registered as one
# ctest test run by run_pytest.py, which exits 77 (skipped, with the reason) when the
# interpreter lacks numpy or pytest or when every test of the file skipped.
#
# The interpreter is Debian's /usr/bin/python3 (python3-numpy, python3-pytest from
# scripts/install-deps.sh), not whichever python3 comes first on PATH: set TSEG_PYTHON3 to
# use another one.
if(TSEG_SANITIZE OR TSEG_FUZZ)
  # The sanitizer runtime must be the first library of a process; an uninstrumented python3
  # cannot load a libtranseg built with it.
  message(STATUS "tests/python: not registered in a sanitizer build")
  return()
endif()

if(EXISTS /usr/bin/python3)
  set(default_python /usr/bin/python3)
else()
  find_program(default_python NAMES python3)
endif()
set(TSEG_PYTHON3 ${default_python} CACHE FILEPATH
    "Python 3 with numpy and pytest for tests/python (Debian: python3-numpy python3-pytest)")

set(python_ok FALSE)
if(TSEG_PYTHON3)
  execute_process(COMMAND ${TSEG_PYTHON3} -c "import numpy, pytest"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
  if(rc EQUAL 0)
    set(python_ok TRUE)
  else()
    string(STRIP "${err}" err)
    string(REGEX REPLACE ".*\n" "" err "${err}")
    message(WARNING "tests/python will be skipped: ${TSEG_PYTHON3} cannot import numpy and "
                    "pytest (${err}); install python3-numpy and python3-pytest "
                    "(scripts/install-deps.sh) or set TSEG_PYTHON3")
  endif()
else()
  message(WARNING "tests/python will be skipped: no python3 found (set TSEG_PYTHON3)")
endif()

# tseg_pytest(NAME FILE LABELS ...): one pytest file as one ctest test.
function(tseg_pytest name file)
  cmake_parse_arguments(T "" "TIMEOUT" "LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT ${TSEG_TEST_TIMEOUT_FAST})
  endif()
  if(TSEG_PYTHON3)
    add_test(NAME ${name}
             COMMAND ${TSEG_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  else()
    add_test(NAME ${name} COMMAND sh -c "echo 'SKIP: no python3 (set TSEG_PYTHON3)'; exit 77")
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" SKIP_RETURN_CODE 77
    TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;\
TSEG_BINARY=$<TARGET_FILE:transeg>;TSEG_BUILD_DIR=${PROJECT_BINARY_DIR};\
TSEG_CMAKE=${CMAKE_COMMAND};TSEG_DATA_DIR=${TSEG_DATA_DIR}")
endfunction()

tseg_pytest(test_python_module test_module.py LABELS fast)
tseg_pytest(test_python_install test_install.py LABELS fast)
tseg_pytest(test_python_data test_data.py LABELS data TIMEOUT ${TSEG_TEST_TIMEOUT_LONG})
