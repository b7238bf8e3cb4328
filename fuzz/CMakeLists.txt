# fuzz/: libFuzzer targets, one per parser or decoder, with a seed corpus in corpus/<target>/
# and a dictionary in dict/<target>.dict where the format has keywords (fuzz/README.md).
# Built with -DTSEG_FUZZ=ON (clang); the top-level CMakeLists adds the sanitizers and the
# coverage instrumentation of the libraries. ctest runs each target once over its corpus
# (label `fuzz`), which replays the seeds and every crash file committed there.

function(tseg_fuzz name)
  add_executable(${name} ${name}.c)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${TSEG_C_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  # Every module's objects come from the static libtranseg (cmake/library.cmake), as for the
  # tests; ARGN names the modules under test and only documents.
  target_link_libraries(${name} PRIVATE tseg_internal Threads::Threads)
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
  add_test(NAME ${name}_corpus COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 600)
endfunction()

foreach(format off obj ply stl)
  tseg_fuzz(fuzz_mesh_${format} tseg_mesh)
endforeach()
tseg_fuzz(fuzz_seg tseg_ingest)
tseg_fuzz(fuzz_labels tseg_ingest)
tseg_fuzz(fuzz_manifest tseg_ingest)
tseg_fuzz(fuzz_readme tseg_ingest)
tseg_fuzz(fuzz_classify tseg_ingest)
tseg_fuzz(fuzz_archive tseg_ingest)
tseg_fuzz(fuzz_store_blobs tseg_index)
target_include_directories(fuzz_store_blobs SYSTEM PRIVATE ${SQLITE3_INCLUDE_DIR})
target_link_libraries(fuzz_store_blobs PRIVATE ${SQLITE3_LIBRARY})
tseg_fuzz(fuzz_param tseg_segment)
tseg_fuzz(fuzz_json tseg_view)
