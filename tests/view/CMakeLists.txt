# tests/view: the page writers (test_<file>.c tests view/<file>.c) and, in headless Chromium,
# the pages themselves (browser_check.py; skipped when Chromium is not installed; `-L browser`).
tseg_test(test_view_json test_json.c LABELS fast LIBS tseg_view)
tseg_test(test_view_page test_page.c LABELS fast LIBS tseg_view tseg_mesh)
tseg_test(test_view_report test_report.c LABELS fast LIBS tseg_view)
tseg_test(test_view_cmd test_cmd_view.c LABELS fast)
add_dependencies(test_view_cmd transeg)

find_program(TSEG_PYTHON3 python3)
if(TSEG_PYTHON3)
  foreach(check view report psb)
    set(name test_view_browser_${check})
    add_test(NAME ${name}
             COMMAND ${TSEG_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py ${check}
                     $<TARGET_FILE:transeg> ${CMAKE_CURRENT_BINARY_DIR}/${name} ${TSEG_DATA_DIR})
    if(check STREQUAL "psb")
      set(labels "data;browser")
    else()
      set(labels "slow;browser")
    endif()
    set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77
                         TIMEOUT ${TSEG_TEST_TIMEOUT_FAST})
  endforeach()
endif()
