# Tests the installed libtranseg as a user meets it (run by ctest as test_api_install):
# `cmake --install` into a fresh prefix, the files it must hold, the version agreeing between
# project(), transeg.pc and `transeg --version`, examples/segment_mesh.c built against the
# installed header with pkg-config and with find_package(transeg) (shared and static), and
# each build run on a generated database in a read-only folder: one .seg line per face,
# nothing written beside the database.
#
# Variables: BUILD_DIR, SOURCE_DIR, WORK (scratch folder), VERSION, CC, C_FLAGS (extra flags
# for the example builds, e.g. the sanitizer ones).
cmake_minimum_required(VERSION 3.18)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

set(prefix ${WORK}/prefix)
execute_process(COMMAND chmod -R u+w ${WORK} ERROR_QUIET)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

# 1. install
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
include(GNUInstallDirs)
file(GLOB libdir LIST_DIRECTORIES true ${prefix}/lib*/pkgconfig)
if(NOT libdir)
  message(FATAL_ERROR "no lib*/pkgconfig under ${prefix}")
endif()
get_filename_component(libdir ${libdir} DIRECTORY)
string(REGEX MATCH "^[0-9]+" major ${VERSION})
foreach(f include/transeg.h include/transeg/version.h bin/transeg)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
foreach(f libtranseg.so libtranseg.so.${major} libtranseg.so.${VERSION} libtranseg.a
          pkgconfig/transeg.pc cmake/transeg/transegConfig.cmake
          cmake/transeg/transegConfigVersion.cmake cmake/transeg/transegTargets.cmake
          cmake/transeg/transegStaticTargets.cmake)
  if(NOT EXISTS ${libdir}/${f})
    message(FATAL_ERROR "not installed: ${libdir}/${f}")
  endif()
endforeach()

# 2. one version everywhere
set(ENV{PKG_CONFIG_PATH} ${libdir}/pkgconfig)
run(pkg-config --modversion transeg)
string(STRIP "${run_out}" pc_version)
run(${prefix}/bin/transeg --version)
string(STRIP "${run_out}" cli_version)
file(STRINGS ${prefix}/include/transeg/version.h header_version
     REGEX "#define TRANSEG_VERSION \"")
if(NOT pc_version STREQUAL VERSION OR NOT cli_version STREQUAL "transeg ${VERSION}"
   OR NOT header_version MATCHES "\"${VERSION}\"")
  message(FATAL_ERROR "versions disagree: project ${VERSION}, transeg.pc '${pc_version}', "
                      "'${cli_version}', header '${header_version}'")
endif()

# 3. the example against the installed header and library: pkg-config, then find_package
run(pkg-config --cflags --libs transeg)
string(STRIP "${run_out}" pc_flags)
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
separate_arguments(extra_flags UNIX_COMMAND "${C_FLAGS}")
run(${CC} -std=c11 -Wall -Wextra -Werror ${extra_flags} ${SOURCE_DIR}/examples/segment_mesh.c
    ${pc_flags} -Wl,-rpath,${libdir} -o ${WORK}/segment_mesh_pc)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples -B ${WORK}/examples -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_C_FLAGS=${C_FLAGS}"
    "-DCMAKE_EXE_LINKER_FLAGS=${C_FLAGS}")
run(${CMAKE_COMMAND} --build ${WORK}/examples)
foreach(exe ${WORK}/segment_mesh_pc ${WORK}/examples/segment_mesh
            ${WORK}/examples/segment_mesh_static)
  if(NOT EXISTS ${exe})
    message(FATAL_ERROR "not built: ${exe}")
  endif()
endforeach()
run(readelf -d ${WORK}/examples/segment_mesh)
if(NOT run_out MATCHES "libtranseg\\.so\\.${major}")
  message(FATAL_ERROR "segment_mesh does not link libtranseg.so.${major}:\n${run_out}")
endif()
run(readelf -d ${WORK}/examples/segment_mesh_static)
if(run_out MATCHES "libtranseg")
  message(FATAL_ERROR "segment_mesh_static links libtranseg dynamically:\n${run_out}")
endif()

# 4. a database (the demo's collection, generated and ingested) in a read-only folder
set(bin ${prefix}/bin/transeg)
run(${bin} generate ${WORK}/collection --per-category 4 --subdivisions 3 --seed 1)
run(${bin} generate ${WORK}/queries --per-category 1 --subdivisions 3 --seed 2)
run(${bin} ingest ${WORK}/demo.db ${WORK}/collection/manifest.tsv -q)
file(MAKE_DIRECTORY ${WORK}/readonly)
file(COPY ${WORK}/demo.db DESTINATION ${WORK}/readonly)
run(chmod 555 ${WORK}/readonly)
set(mesh ${WORK}/queries/Cross/Cross01.off)
file(STRINGS ${mesh} header LIMIT_COUNT 2)
list(GET header 1 counts)
string(REGEX MATCH "^[0-9]+ +([0-9]+)" counts "${counts}")
set(n_faces ${CMAKE_MATCH_1})
foreach(exe ${WORK}/segment_mesh_pc ${WORK}/examples/segment_mesh
            ${WORK}/examples/segment_mesh_static)
  get_filename_component(name ${exe} NAME)
  set(seg ${WORK}/${name}.seg)
  run(${exe} ${WORK}/readonly/demo.db ${mesh} ${seg})
  file(STRINGS ${seg} lines)
  list(LENGTH lines n_lines)
  if(NOT n_lines EQUAL n_faces)
    message(FATAL_ERROR "${name}: ${n_lines} lines in ${seg} for ${n_faces} faces")
  endif()
  foreach(line ${lines})
    if(NOT line MATCHES "^[0-9]+$")
      message(FATAL_ERROR "${name}: '${line}' in ${seg} is not a segment id")
    endif()
  endforeach()
  message(STATUS "${name}: ${run_out}")
endforeach()
file(GLOB beside ${WORK}/readonly/*)
if(NOT beside STREQUAL "${WORK}/readonly/demo.db")
  message(FATAL_ERROR "files beside the read-only database: ${beside}")
endif()
# The same segmentation from every build.
file(READ ${WORK}/segment_mesh_pc.seg a)
file(READ ${WORK}/segment_mesh_static.seg b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "the shared and the static build disagree")
endif()
run(chmod 755 ${WORK}/readonly)
