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
