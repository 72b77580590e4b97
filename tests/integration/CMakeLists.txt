cdemo_add_test(NAME experiment_test SOURCES experiment_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 300)
add_dependencies(experiment_test cdemo_experiment robot_agent corrections_store teacher_station)
