tseg_test(test_api_transeg test_transeg.c SHARED LABELS fast)
add_dependencies(test_api_transeg transeg)

# cmake --install into a scratch prefix and examples/segment_mesh.c built against it.
if(TSEG_SANITIZE)
  set(TSEG_EXAMPLE_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME test_api_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install
                 -DVERSION=${PROJECT_VERSION} -DCC=${CMAKE_C_COMPILER}
                 -DC_FLAGS=${TSEG_EXAMPLE_FLAGS} -P ${CMAKE_CURRENT_SOURCE_DIR}/test_install.cmake)
set_tests_properties(test_api_install PROPERTIES LABELS slow TIMEOUT 600)
