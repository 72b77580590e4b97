cdemo_add_test(NAME sim_test
  SOURCES scenario_test.cpp physics_test.cpp ground_truth_test.cpp cases_test.cpp rollout_test.cpp
    estimate_primitives_test.cpp pose_estimator_test.cpp
  LIBS cdemo_sim
  LABELS sim
  TIMEOUT 120)
