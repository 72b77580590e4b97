cdemo_add_test(NAME replay_test SOURCES replay_test.cpp LIBS cdemo_replay cdemo_formats
  LABELS robot_agent)
add_dependencies(replay_test cdemo_replay_tool)

cdemo_add_test(NAME fsm_test SOURCES fsm_test.cpp LIBS cdemo_behavior LABELS robot_agent)
cdemo_add_test(NAME trial_runner_test SOURCES trial_runner_test.cpp LIBS cdemo_agent
  LABELS robot_agent)
cdemo_add_test(NAME robot_agent_cli_test SOURCES robot_agent_cli_test.cpp
  LIBS cdemo_agent cdemo_formats nlohmann_json::nlohmann_json LABELS robot_agent multiprocess)
add_dependencies(robot_agent_cli_test robot_agent)

# Robot-side code builds and links without the simulator (issue 15). fsm_test is a binary
# of robot-side code only: the FSM, ball and free-space perception, the hardware
# interfaces and the decision core. Two checks:
#  1. at configure time, the link closure of cdemo_behavior holds no simulator or
#     renderer target;
#  2. in ctest, nm finds no cdemo::sim symbol (so no sim::WorldState, no world_.ball)
#     and no renderer in the robot-side libraries and in fsm_test, while the same check
#     does find cdemo::sim::Simulator in the sim backend (it can fail).
function(cdemo_link_closure target out_var)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue current)
    if(current IN_LIST seen OR NOT TARGET ${current})
      continue()
    endif()
    list(APPEND seen ${current})
    get_target_property(type ${current} TYPE)
    get_target_property(deps ${current} INTERFACE_LINK_LIBRARIES)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(direct ${current} LINK_LIBRARIES)
      if(direct)
        list(APPEND deps ${direct})
      endif()
    endif()
    foreach(dep IN LISTS deps)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
      if(dep AND NOT dep MATCHES "^\\$<" AND NOT dep MATCHES "-NOTFOUND$")
        list(APPEND queue ${dep})
      endif()
    endforeach()
  endwhile()
  set(${out_var} ${seen} PARENT_SCOPE)
endfunction()

set(CDEMO_ROBOT_SIDE_TARGETS cdemo_behavior cdemo_vision cdemo_hardware cdemo_geometry cdemo_core
  cdemo_teacher_link)
foreach(robot_side IN LISTS CDEMO_ROBOT_SIDE_TARGETS)
  cdemo_link_closure(${robot_side} closure)
  foreach(forbidden cdemo_sim cdemo_renderer cdemo_sim_backend cdemo_plot)
    if(forbidden IN_LIST closure)
      message(FATAL_ERROR "robot-side target ${robot_side} links ${forbidden}: ${closure}")
    endif()
  endforeach()
endforeach()

add_test(NAME robot_side_links_no_simulator
  COMMAND ${CMAKE_COMMAND}
    -DNM=${CMAKE_NM}
    "-DROBOT_SIDE=$<TARGET_FILE:fsm_test>;$<TARGET_FILE:cdemo_behavior>;$<TARGET_FILE:cdemo_vision>;$<TARGET_FILE:cdemo_teacher_link>"
    "-DSIM_SIDE=$<TARGET_FILE:cdemo_sim_backend>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/robot_side_check.cmake)
set_tests_properties(robot_side_links_no_simulator PROPERTIES LABELS robot_agent TIMEOUT 120)

# Hostile input to the real programs (issue 13).
cdemo_add_test(NAME hostile_input_cli_test SOURCES hostile_input_cli_test.cpp
  LIBS cdemo_formats LABELS robot_agent TIMEOUT 300)
add_dependencies(hostile_input_cli_test robot_agent cdemo_replay_tool corrections_store
  cdemo_experiment)

# The robustness sweep (issue 24), on fixed seeds and small enough for CI: every trial of
# the hand-coded robot must reach its first decision within 60 s, from start distances
# 0.3-1.5 m in 2 cm steps (the band 0.57-0.60 m lies between the two cameras' images at
# one search tilt), and on 20 random layouts.
add_test(NAME robustness_sweep_start_distances
  COMMAND cdemo_sweep --scenario ${CMAKE_SOURCE_DIR}/scenarios/case1.yaml --kind start
    --from 0.3 --to 1.5 --step 0.02 --trials 3 --quick --first-decision-s 60
    --fail-on-no-decision --jobs 2 --no-progress --worst 5)
set_tests_properties(robustness_sweep_start_distances PROPERTIES LABELS robot_agent TIMEOUT 300)
add_test(NAME robustness_sweep_random_layouts
  COMMAND cdemo_sweep --kind random --layouts 20 --layout-seed 1 --trials 3 --quick
    --first-decision-s 60 --fail-on-no-decision --jobs 2
    --no-progress --worst 5)
set_tests_properties(robustness_sweep_random_layouts PROPERTIES LABELS robot_agent TIMEOUT 300)
add_dependencies(robot_agent_cli_test cdemo_sweep)

# The perception error model and the robot-FSM rollouts of the oracle's confirmation.
cdemo_add_test(NAME robot_model_test SOURCES robot_model_test.cpp
  LIBS cdemo_robot_model cdemo_perception_measure LABELS robot_agent)
add_test(NAME PerceptionModelCli.MeasuresValidatesAndRefusesBadInput
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/perception_model_cli_test.sh
    $<TARGET_FILE:cdemo_perception_model> ${PROJECT_SOURCE_DIR})
set_tests_properties(PerceptionModelCli.MeasuresValidatesAndRefusesBadInput PROPERTIES
  LABELS robot_agent TIMEOUT 120)
add_dependencies(robot_model_test cdemo_perception_model)
