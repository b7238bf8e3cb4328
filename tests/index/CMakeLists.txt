tseg_test(test_index_store test_store.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_nn test_nn.c LABELS fast LIBS tseg_index tseg_mesh)
tseg_test(test_index_retrieve test_retrieve.c LABELS fast LIBS tseg_index tseg_segment)
