# A program built against an installed transeg, as any user builds one:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<transeg prefix>
#   cmake --build build-examples
# segment_mesh links the shared libtranseg, segment_mesh_static the static one.
cmake_minimum_required(VERSION 3.18)
project(transeg_examples C)

find_package(transeg 0.1 REQUIRED)

add_executable(segment_mesh segment_mesh.c)
target_link_libraries(segment_mesh PRIVATE transeg::transeg)

if(TARGET transeg::transeg_static)
  add_executable(segment_mesh_static segment_mesh.c)
  target_link_libraries(segment_mesh_static PRIVATE transeg::transeg_static)
endif()
