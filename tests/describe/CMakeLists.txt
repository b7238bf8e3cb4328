tseg_test(test_describe_segment test_segment.c LABELS fast LIBS tseg_describe tseg_mesh)
tseg_test(test_describe_signature test_signature.c LABELS fast LIBS tseg_index tseg_describe tseg_mesh)
tseg_test(test_describe_boundary test_boundary.c LABELS fast LIBS tseg_describe tseg_mesh)
tseg_test(test_describe_retrieval test_retrieval.c LABELS fast LIBS tseg_describe tseg_mesh)
