file(GLOB TSEG_DESCRIBE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
tseg_module(tseg_describe ${TSEG_DESCRIBE_SOURCES})
target_link_libraries(tseg_describe PUBLIC tseg_mesh tseg_core PRIVATE Threads::Threads)
