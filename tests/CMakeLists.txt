# tests/ mirrors the tree: tests/<module>/test_<file>.c tests <module>/<file>.c.
# tseg_test(NAME SOURCE LABELS "fast;data" LIBS ...) registers one executable. LIBS names the
# modules under test and any third-party library a test calls itself; every test links the
# static libtranseg (tseg_internal), which holds all modules, so module names only document.
# SHARED links the shared libtranseg instead (tests of the public API, transeg.h alone).
get_filename_component(TSEG_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
set(TSEG_DATA_DIR ${TSEG_SHARED_DIR}/data CACHE PATH "Benchmark archives (../shared/data)")

# Timeouts fit a loaded 2-core machine (every test shares it with builds and benchmarks):
# TIMEOUT given to tseg_test wins; otherwise `fast` tests get TSEG_TEST_TIMEOUT_FAST and
# `slow` / `data` ones TSEG_TEST_TIMEOUT_LONG (seconds).
set(TSEG_TEST_TIMEOUT_FAST 600 CACHE STRING "ctest timeout of fast tests (s)")
set(TSEG_TEST_TIMEOUT_LONG 1800 CACHE STRING "ctest timeout of slow and data tests (s)")

function(tseg_test name source)
  cmake_parse_arguments(T "SHARED" "TIMEOUT" "LABELS;LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE ${TSEG_C_WARNINGS} -Wno-unused-function)
  target_compile_definitions(${name} PRIVATE TSEG_DATA_DIR="${TSEG_DATA_DIR}"
                             TSEG_BINARY="$<TARGET_FILE:transeg>"
                             TSEG_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
  get_property(modules GLOBAL PROPERTY TSEG_MODULES)
  if(T_SHARED)
    set(libs transeg_shared)
    if(TSEG_SANITIZE OR TSEG_FUZZ)
      # The sanitized shared library needs UBSan's C++ half, which only a C++ link brings.
      set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
    endif()
  else()
    set(libs tseg_internal Threads::Threads)
  endif()
  foreach(lib ${T_LIBS})
    if(NOT lib IN_LIST modules)
      list(APPEND libs ${lib})
    endif()
  endforeach()
  target_link_libraries(${name} PRIVATE ${libs})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_LABELS)
    set(T_LABELS fast)
  endif()
  if(NOT T_TIMEOUT)
    if("data" IN_LIST T_LABELS OR "slow" IN_LIST T_LABELS)
      set(T_TIMEOUT ${TSEG_TEST_TIMEOUT_LONG})
    else()
      set(T_TIMEOUT ${TSEG_TEST_TIMEOUT_FAST})
    endif()
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" SKIP_RETURN_CODE 77
                       TIMEOUT ${T_TIMEOUT})
endfunction()

foreach(module core mesh describe index ingest segment eval view api cli fuzz python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
