# cli/: the transeg binary. It links the static libtranseg (tseg_internal: the library plus
# the modules' header folders, since the subcommands compose the internal stages directly).
file(GLOB TSEG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(transeg ${TSEG_CLI_SOURCES})
target_compile_options(transeg PRIVATE ${TSEG_C_WARNINGS})
target_link_libraries(transeg PRIVATE tseg_internal Threads::Threads)
set_target_properties(transeg PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
