# tests/index: one executable per source file of index/ (test_<file>.c tests index/<file>.c).
tseg_test(test_index_store test_store.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_store_shapes test_store_shapes.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_store_segmentations test_store_segmentations.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_store_labels test_store_labels.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_store_segments test_store_segments.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_store_boundary test_store_boundary.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_store_summary test_store_summary.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_nn test_nn.c LABELS fast LIBS tseg_index tseg_mesh)
