tseg_module(tseg_core status.c alloc.c rng.c vec.c file.c)
target_link_libraries(tseg_core PUBLIC m)
