# tests/fuzz: every fuzz target (fuzz/) replays its committed corpus in the ordinary build, so
# CI checks the parsers' contracts on the seeds and the fixed crash inputs without clang. The
# fuzz build (-DTSEG_FUZZ=ON) replays them through libFuzzer instead (label fuzz).
if(NOT TSEG_FUZZ)
  foreach(target fuzz_mesh_off fuzz_mesh_obj fuzz_mesh_ply fuzz_mesh_stl fuzz_seg fuzz_labels
                 fuzz_manifest fuzz_readme fuzz_classify fuzz_archive fuzz_store_blobs fuzz_param)
    tseg_test(test_${target}_corpus test_corpus.c LABELS fast)
    target_include_directories(test_${target}_corpus PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
    target_compile_definitions(test_${target}_corpus PRIVATE
                               TSEG_FUZZ_SOURCE="${PROJECT_SOURCE_DIR}/fuzz/${target}.c"
                               TSEG_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus/${target}")
  endforeach()
  target_include_directories(test_fuzz_store_blobs_corpus SYSTEM PRIVATE ${SQLITE3_INCLUDE_DIR})
  target_link_libraries(test_fuzz_store_blobs_corpus PRIVATE ${SQLITE3_LIBRARY})
endif()
