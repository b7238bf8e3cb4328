tseg_test(test_core_alloc test_alloc.c LIBS tseg_core)
tseg_test(test_core_rng test_rng.c LIBS tseg_core)
tseg_test(test_core_file test_file.c LIBS tseg_core)
