# api/: the public API (transeg.h) over index/ and segment/. transeg/version.h is generated
# from the project's VERSION.
configure_file(transeg_version.h.in ${PROJECT_BINARY_DIR}/include/transeg/version.h @ONLY)
tseg_module(tseg_api transeg.c retrieve.c)
target_include_directories(tseg_api PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
target_link_libraries(tseg_api PUBLIC tseg_segment tseg_index tseg_describe tseg_mesh tseg_core)
