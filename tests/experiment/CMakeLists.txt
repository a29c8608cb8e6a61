# The paper's experiment (tools/coop-sim): a scenario run end to end, asserting the issue's trends.
# Release: the full default scenario on MuJoCo (about 20-40 s). Debug (the sanitizer preset): a short
# scenario on the model plant (COOP_EXPERIMENT_SHORT) with the invariants that hold from the first repetition.
if(TARGET coop_experiment)
  coop_add_test(coop_test_experiment SOURCES test_experiment.cpp LIBS coop_experiment TIMEOUT 900)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_definitions(coop_test_experiment PRIVATE COOP_EXPERIMENT_SHORT)
  endif()
endif()

# coop-sim over every transport against its simulated far side (docs/experiment.md, "Transports").
if(TARGET coop_experiment)
  coop_add_test(coop_test_experiment_transports SOURCES test_transports.cpp LIBS coop_experiment TIMEOUT 2400)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")  # the sanitizer preset: one repetition (about 15 min for two)
    target_compile_definitions(coop_test_experiment_transports PRIVATE COOP_EXPERIMENT_SHORT)
  endif()
endif()

# The fault campaign (docs/reliability.md): Release the whole campaign on MuJoCo; the sanitizer preset a
# short form on the model plant.
if(TARGET coop_experiment)
  coop_add_test(coop_test_fault_campaign SOURCES test_fault_campaign.cpp LIBS coop_experiment TIMEOUT 1800)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_definitions(coop_test_fault_campaign PRIVATE COOP_EXPERIMENT_SHORT)
  endif()
endif()

# The soak (docs/reliability.md): 200 repetitions on the model plant with a creeping rod; the sanitizer
# preset 12.
if(TARGET coop_experiment)
  coop_add_test(coop_test_soak SOURCES test_soak.cpp LIBS coop_experiment TIMEOUT 1800)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_definitions(coop_test_soak PRIVATE COOP_EXPERIMENT_SHORT)
  endif()
endif()

# coop-sim refuses a bad campaign parameter with a message naming it (exit 2).
if(TARGET coop-sim)
  add_test(NAME coop_sim_faults_refuses_bad_parameters
           COMMAND coop-sim --faults ${CMAKE_CURRENT_BINARY_DIR}/refused.json --fault-transports fri,profibus)
  set_tests_properties(coop_sim_faults_refuses_bad_parameters PROPERTIES
    PASS_REGULAR_EXPRESSION "unknown transport 'profibus'" TIMEOUT 60)
  add_test(NAME coop_sim_faults_refuses_bad_phase
           COMMAND coop-sim --faults ${CMAKE_CURRENT_BINARY_DIR}/refused.json --fault-phase 0)
  set_tests_properties(coop_sim_faults_refuses_bad_phase PROPERTIES
    PASS_REGULAR_EXPRESSION "phase must be in \\(0, 1\\)" TIMEOUT 60)
endif()

# coop-sim --seeds: the seed list, the metrics and the statistics; and two short runs in two processes.
if(TARGET coop_experiment)
  coop_add_test(coop_test_sweep SOURCES test_sweep.cpp LIBS coop_experiment)
  # the deviation from the skill's path (tools/coop-sim/path_distance.hpp) against closed forms
  coop_add_test(coop_test_path_distance SOURCES test_path_distance.cpp LIBS coop_experiment)
endif()
if(TARGET coop-sim)
  add_test(NAME coop_sim_sweep
           COMMAND bash -c "rm -rf \"$1\" && \"$0\" --seeds 1-2 --plant model --repetitions 2 --relearn-max 1 --no-sloppy-check --output \"$1\" && grep -q '\"seed\": 2' \"$1/sweep.json\" && grep -q '\"exit_code\": 0' \"$1/sweep.json\" && test -f \"$1/seed-1/summary.json\""
                   $<TARGET_FILE:coop-sim> ${CMAKE_CURRENT_BINARY_DIR}/sweep)
  set_tests_properties(coop_sim_sweep PROPERTIES TIMEOUT 300)
  add_test(NAME coop_sim_sweep_refuses_bad_seeds COMMAND coop-sim --seeds 3-1)
  set_tests_properties(coop_sim_sweep_refuses_bad_seeds PROPERTIES
    PASS_REGULAR_EXPRESSION "--seeds: '3-1' is not a seed" TIMEOUT 60)
endif()
