cdemo_add_test(NAME formats_test SOURCES json_formats_test.cpp config_files_test.cpp input_test.cpp
  output_file_test.cpp LIBS cdemo_formats cdemo_util SQLite::SQLite3 LABELS formats)
