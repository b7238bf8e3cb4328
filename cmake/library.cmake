# libtranseg: the objects of every module (tseg_module in the top-level CMakeLists.txt) in one
# shared library, libtranseg.so.MAJOR, which exports the public API of api/transeg.h and
# nothing else (hidden visibility plus the version script api/transeg.map), and one static
# library, libtranseg.a, which holds every symbol (the transeg binary and the tests use the
# modules' own headers as well).
#
# The third-party libraries each module links PRIVATE are collected here and linked PRIVATE to
# both libraries: they never appear in the public header, and a user of the shared library
# links only libtranseg (a static user gets them from transeg.pc's Libs.private or the CMake
# package's transeg::transeg_static).
get_property(TSEG_MODULES GLOBAL PROPERTY TSEG_MODULES)
set(TSEG_OBJECTS "")
set(TSEG_THIRD_PARTY "")
foreach(module ${TSEG_MODULES})
  list(APPEND TSEG_OBJECTS $<TARGET_OBJECTS:${module}>)
  get_target_property(module_libs ${module} LINK_LIBRARIES)
  if(module_libs)
    foreach(lib ${module_libs})
      if(NOT lib IN_LIST TSEG_MODULES)
        list(APPEND TSEG_THIRD_PARTY ${lib})
      endif()
    endforeach()
  endif()
endforeach()
list(REMOVE_DUPLICATES TSEG_THIRD_PARTY)

add_library(transeg_shared SHARED ${TSEG_OBJECTS})
add_library(transeg_static STATIC ${TSEG_OBJECTS})
foreach(lib transeg_shared transeg_static)
  target_link_libraries(${lib} PRIVATE ${TSEG_THIRD_PARTY})
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/api>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${lib} PROPERTIES OUTPUT_NAME transeg LINKER_LANGUAGE CXX)
endforeach()
set_target_properties(transeg_shared PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME transeg
  LINK_DEPENDS ${PROJECT_SOURCE_DIR}/api/transeg.map)
set_target_properties(transeg_static PROPERTIES EXPORT_NAME transeg_static)
# The OpenMesh bridge is C++: a C-only project linking the installed static library with its C
# linker needs the C++ runtime named (transeg.pc's Libs.private names it too).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_link_libraries(transeg_static INTERFACE $<INSTALL_INTERFACE:stdc++>)
endif()
target_link_options(transeg_shared PRIVATE
  -Wl,--version-script=${PROJECT_SOURCE_DIR}/api/transeg.map)
# A sanitized shared library leaves the runtime's symbols to the executable that loads it.
if(NOT TSEG_SANITIZE AND NOT TSEG_FUZZ)
  target_link_options(transeg_shared PRIVATE -Wl,--no-undefined)
endif()

# What the binary and the tests link: the static library with every module's header folder.
add_library(tseg_internal INTERFACE)
target_link_libraries(tseg_internal INTERFACE transeg_static)
foreach(module ${TSEG_MODULES})
  target_include_directories(tseg_internal INTERFACE
    $<TARGET_PROPERTY:${module},INTERFACE_INCLUDE_DIRECTORIES>)
endforeach()
