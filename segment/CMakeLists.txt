# segment/: OpenBLAS in the reconstruction files (BLAS) and in eigen.c (LAPACK dstevr),
# GLPK only in the ILP files.
file(GLOB TSEG_SEGMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
tseg_module(tseg_segment ${TSEG_SEGMENT_SOURCES})
target_include_directories(tseg_segment SYSTEM PRIVATE ${CBLAS_INCLUDE_DIR} ${GLPK_INCLUDE_DIR})
target_link_libraries(tseg_segment PUBLIC tseg_describe tseg_mesh tseg_core
                      PRIVATE ${OPENBLAS_LIBRARY} ${GLPK_LIBRARY} Threads::Threads)
