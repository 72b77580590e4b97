cdemo_add_test(NAME dds_adapter_test SOURCES dds_adapter_test.cpp LIBS cdemo_dds LABELS dds threaded)
cdemo_add_test(NAME dds_instances_test SOURCES dds_instances_test.cpp LIBS cdemo_dds LABELS dds threaded)
