cdemo_add_test(NAME core_test SOURCES selectors_test.cpp similarity_test.cpp correction_index_test.cpp reuse_test.cpp free_space_test.cpp l1_scan_test.cpp LIBS cdemo_core LABELS core)
