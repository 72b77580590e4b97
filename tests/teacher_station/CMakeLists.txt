cdemo_add_test(NAME station_model_test SOURCES station_model_test.cpp
  LIBS cdemo_station_model LABELS teacher_station TIMEOUT 60)
cdemo_add_test(NAME teacher_link_test SOURCES teacher_link_test.cpp
  LIBS cdemo_teacher_link spdlog::spdlog LABELS teacher_station multiprocess TIMEOUT 120)
add_dependencies(teacher_link_test teacher_station)
cdemo_add_test(NAME oracle_policy_test SOURCES oracle_policy_test.cpp
  LIBS cdemo_oracle LABELS teacher_station TIMEOUT 60)
cdemo_add_test(NAME station_tmux_test SOURCES station_tmux_test.cpp
  LIBS cdemo_teacher_link cdemo_store_client cdemo_session LABELS teacher_station multiprocess
  TIMEOUT 240)
add_dependencies(station_tmux_test teacher_station corrections_store)
cdemo_add_test(NAME station_keys_tmux_test SOURCES station_keys_tmux_test.cpp
  LIBS cdemo_teacher_link cdemo_store_client LABELS teacher_station multiprocess TIMEOUT 300)
add_dependencies(station_keys_tmux_test teacher_station corrections_store)
cdemo_add_test(NAME station_layout_tmux_test SOURCES station_layout_tmux_test.cpp
  LIBS cdemo_teacher_link cdemo_store_client LABELS teacher_station multiprocess TIMEOUT 240)
add_dependencies(station_layout_tmux_test teacher_station corrections_store)
cdemo_add_test(NAME station_answers_tmux_test SOURCES station_answers_tmux_test.cpp
  LIBS cdemo_teacher_link cdemo_store_client LABELS teacher_station multiprocess TIMEOUT 240)
add_dependencies(station_answers_tmux_test teacher_station corrections_store)
cdemo_add_test(NAME teacher_session_test SOURCES session_test.cpp
  LIBS cdemo_store_client cdemo_formats nlohmann_json::nlohmann_json LABELS teacher_station
  multiprocess TIMEOUT 240)
add_dependencies(teacher_session_test teacher_station corrections_store robot_agent)
cdemo_add_test(NAME malformed_samples_test SOURCES malformed_samples_test.cpp
  LIBS cdemo_dds LABELS teacher_station multiprocess TIMEOUT 120)
add_dependencies(malformed_samples_test teacher_station robot_agent)
cdemo_add_test(NAME station_link_test SOURCES station_link_test.cpp
  LIBS cdemo_station_link LABELS teacher_station threaded TIMEOUT 60)
cdemo_add_test(NAME headless_loop_test SOURCES headless_loop_test.cpp
  LIBS cdemo_station_headless LABELS teacher_station threaded TIMEOUT 60)
