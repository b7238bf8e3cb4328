# tests/segment: one executable per segment/ source file.
tseg_test(test_segment_sparse test_sparse.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_select test_select.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_label test_label.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_patches test_patches.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_randcuts test_randcuts.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_pipeline test_pipeline.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_consensus test_consensus.c LABELS fast LIBS tseg_segment)
tseg_test(test_segment_spatial test_spatial.c LABELS fast LIBS tseg_segment)
