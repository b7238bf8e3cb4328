# tests/ingest: one executable per source file of ingest/ (test_<file>.c tests ingest/<file>.c).
# Append new tests below, one line each.
tseg_test(test_ingest_text test_text.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_segfile test_segfile.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_source test_source.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_layout test_layout.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_layout_classify test_layout_classify.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_layout_pending test_layout_pending.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_layout_psb test_layout_psb.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_layout_manifest test_layout_manifest.c LABELS fast LIBS tseg_ingest)
tseg_test(test_ingest_layout_data test_layout_data.c LABELS data LIBS tseg_ingest)
tseg_test(test_ingest_ingest test_ingest.c LABELS fast LIBS tseg_ingest tseg_index tseg_describe tseg_mesh)
tseg_test(test_ingest_ingest_data test_ingest_data.c LABELS data LIBS tseg_ingest tseg_index tseg_describe tseg_mesh)
# The same executable, slow: an ingest started while another process holds the write lock for
# 40 s completes with every shape.
add_test(NAME test_ingest_held_lock COMMAND test_ingest_ingest --hold-lock 40)
set_tests_properties(test_ingest_held_lock PROPERTIES LABELS slow SKIP_RETURN_CODE 77
                     TIMEOUT ${TSEG_TEST_TIMEOUT_LONG})
