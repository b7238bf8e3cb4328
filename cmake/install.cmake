# cmake --install: libtranseg (shared and static), the public header transeg.h with
# transeg/version.h, transeg.pc, the CMake package (find_package(transeg): transeg::transeg,
# the shared library, and transeg::transeg_static) and the transeg binary.
include(CMakePackageConfigHelpers)
set(TSEG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/transeg)

install(TARGETS transeg_shared EXPORT transegTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS transeg_static EXPORT transegStaticTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS transeg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/api/transeg.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/transeg/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/transeg)

install(EXPORT transegTargets NAMESPACE transeg:: DESTINATION ${TSEG_CMAKE_DIR})
install(EXPORT transegStaticTargets NAMESPACE transeg:: DESTINATION ${TSEG_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/transegConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/transegConfig.cmake
                              INSTALL_DESTINATION ${TSEG_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/transegConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/transegConfig.cmake
              ${PROJECT_BINARY_DIR}/transegConfigVersion.cmake
        DESTINATION ${TSEG_CMAKE_DIR})

# transeg.pc: relocatable (prefix from the file's own place, so `cmake --install --prefix X`
# needs no reconfigure). Libs.private lists the third-party libraries for static linking.
file(RELATIVE_PATH TSEG_PC_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" TSEG_PC_PREFIX "${TSEG_PC_PREFIX}")
set(TSEG_PC_LIBS_PRIVATE "")
foreach(lib ${TSEG_THIRD_PARTY})
  if(lib STREQUAL "Threads::Threads")
    set(flag -pthread)
  else()
    if(TARGET ${lib})
      get_target_property(lib ${lib} LOCATION)
    endif()
    if(IS_ABSOLUTE "${lib}")
      get_filename_component(lib "${lib}" NAME_WE)
      string(REGEX REPLACE "^lib" "" lib "${lib}")
    endif()
    set(flag -l${lib})
  endif()
  string(APPEND TSEG_PC_LIBS_PRIVATE " ${flag}")
endforeach()
string(APPEND TSEG_PC_LIBS_PRIVATE " -lstdc++")
configure_file(${PROJECT_SOURCE_DIR}/cmake/transeg.pc.in ${PROJECT_BINARY_DIR}/transeg.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/transeg.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
