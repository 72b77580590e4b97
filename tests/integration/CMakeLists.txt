cdemo_add_test(NAME experiment_test SOURCES experiment_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS integration multiprocess TIMEOUT 300)
add_dependencies(experiment_test cdemo_experiment robot_agent corrections_store teacher_station)
if(CDEMO_HAVE_ETCD)
  target_compile_definitions(experiment_test PRIVATE CDEMO_HAVE_ETCD=1)
endif()
# The experiment's statistics and verdict rule, and the exact quantiles under them.
cdemo_add_test(NAME tables_test SOURCES tables_test.cpp
  LIBS cdemo_experiment_lib cdemo_util LABELS experiment)
# Issue 11: the launcher and a station that fails; no database deleted without a copy.
cdemo_add_test(NAME launcher_failure_test SOURCES launcher_failure_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS integration multiprocess TIMEOUT 240)
add_dependencies(launcher_failure_test cdemo_experiment robot_agent corrections_store
  teacher_station)
# What teaching can achieve on a layout at best (cdemo_policy_bounds).
cdemo_add_test(NAME policy_bounds_test SOURCES policy_bounds_test.cpp
  LIBS cdemo_policy_bounds_lib LABELS experiment)
add_test(NAME PolicyBoundsCli.PrintsTheTableAndRefusesAMissingScenario
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/policy_bounds_cli_test.sh
    $<TARGET_FILE:cdemo_policy_bounds> ${PROJECT_SOURCE_DIR})
set_tests_properties(PolicyBoundsCli.PrintsTheTableAndRefusesAMissingScenario PROPERTIES
  LABELS experiment TIMEOUT 60)
# The bad-input battery of issue 26: every input kind to the real programs, counted.
cdemo_add_test(NAME bad_input_battery_test SOURCES bad_input_battery_test.cpp
  LABELS integration multiprocess TIMEOUT 600)
add_dependencies(bad_input_battery_test corrections_store robot_agent teacher_station
  cdemo_experiment cdemo_policy_bounds cdemo_replay_tool)
# Issue 25: same seeds, same corrections and trials.csv, whatever the load and --jobs.
cdemo_add_test(NAME reproducibility_test SOURCES reproducibility_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS integration multiprocess TIMEOUT 900)
add_dependencies(reproducibility_test cdemo_experiment robot_agent corrections_store
  teacher_station)
# Issue 25: the session file, --from-session and cdemo_replay --session.
cdemo_add_test(NAME session_test SOURCES session_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS integration multiprocess TIMEOUT 700)
add_dependencies(session_test cdemo_experiment robot_agent corrections_store teacher_station
  cdemo_replay_tool)
# Issue 25: ask mode in the paper's protocol: its report, reproducibility and session.
cdemo_add_test(NAME ask_mode_test SOURCES ask_mode_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS integration multiprocess TIMEOUT 400)
add_dependencies(ask_mode_test cdemo_experiment robot_agent corrections_store teacher_station)
# Issue 25: HA+CD+FM follows --config; the teaching summary's counts.
cdemo_add_test(NAME beyond_paper_test SOURCES beyond_paper_test.cpp
  LIBS cdemo_experiment_lib cdemo_formats cdemo_core LABELS experiment)
