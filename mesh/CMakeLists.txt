# mesh/: the triangle mesh. OpenMesh stays in openmesh_bridge.cpp, Embree in raycast.c.
file(GLOB TSEG_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
tseg_module(tseg_mesh ${TSEG_MESH_SOURCES})
target_link_libraries(tseg_mesh PUBLIC tseg_core PRIVATE OpenMeshCore OpenMeshTools embree
                      Threads::Threads)
target_compile_definitions(tseg_mesh PRIVATE _USE_MATH_DEFINES)
