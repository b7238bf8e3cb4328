# transeg: database-backed shape retrieval and segment transfer.
cmake_minimum_required(VERSION 3.18)
# The one version number: libtranseg's SONAME (libtranseg.so.MAJOR), transeg/version.h,
# transeg.pc, the CMake package version file and `transeg --version` all take it from here.
project(transeg VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(TSEG_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(TSEG_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang; implies the sanitizers)"
       OFF)

set(TSEG_C_WARNINGS -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
    -Wconversion)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(TSEG_FUZZ AND NOT (CMAKE_C_COMPILER_ID MATCHES "Clang" AND
                       CMAKE_CXX_COMPILER_ID MATCHES "Clang"))
  message(FATAL_ERROR "TSEG_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()
# Sanitizers go on every object and every link, so whatever links together agrees (the fuzz
# build includes them: a parser's out-of-bounds read must stop the fuzzer).
if(TSEG_SANITIZE OR TSEG_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- third-party libraries (each linked PRIVATE to the one module that uses it) ---
find_package(Threads REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(embree 3 REQUIRED)
find_path(SQLITE3_INCLUDE_DIR sqlite3.h REQUIRED)
find_library(SQLITE3_LIBRARY sqlite3 REQUIRED)
find_path(FLANN_INCLUDE_DIR flann/flann.h REQUIRED)
find_library(FLANN_LIBRARY flann REQUIRED)
find_library(LZ4_LIBRARY lz4 REQUIRED)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
find_path(CBLAS_INCLUDE_DIR cblas.h PATHS /usr/include/x86_64-linux-gnu/openblas-pthread
          /usr/include/openblas REQUIRED)
find_library(OPENBLAS_LIBRARY openblas REQUIRED)
find_package(LibArchive REQUIRED)

# Every module is an OBJECT library: its objects go into libtranseg (cmake/library.cmake),
# compiled once, position-independent for the shared library, with hidden visibility so that
# the shared library exports the public API (api/transeg.h) and nothing else.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_C_VISIBILITY_PRESET hidden)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

function(tseg_module name)
  add_library(${name} OBJECT ${ARGN})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
  target_compile_options(${name} PRIVATE $<$<COMPILE_LANGUAGE:C>:${TSEG_C_WARNINGS}>)
  if(TSEG_FUZZ)
    # Coverage feedback for libFuzzer, in the library code only; its callbacks come with the
    # sanitizer runtime, so the ordinary executables link too.
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
  set_property(GLOBAL APPEND PROPERTY TSEG_MODULES ${name})
endfunction()

add_subdirectory(core)
add_subdirectory(mesh)
add_subdirectory(describe)
add_subdirectory(index)
add_subdirectory(ingest)
add_subdirectory(segment)
add_subdirectory(eval)
add_subdirectory(view)
add_subdirectory(api)
include(cmake/library.cmake)
add_subdirectory(cli)
add_subdirectory(python)
include(cmake/install.cmake)

enable_testing()
add_subdirectory(tests)
if(TSEG_FUZZ)
  add_subdirectory(fuzz)
endif()
