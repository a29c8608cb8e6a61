# Simulation HAL: co-worker, robot port, plants (docs/simulation.md, docs/robot-port.md).
coop_add_test(coop_test_sim_coworker SOURCES test_coworker.cpp LIBS coop::hal_sim)
coop_add_test(coop_test_sim_port SOURCES test_sim_port.cpp test_control_cycle.cpp LIBS coop::hal_sim coop::hal_posix)
if(TARGET coop_hal_mujoco)
  coop_add_test(coop_test_sim_plants SOURCES test_plants.cpp LIBS coop::hal_sim coop::hal_mujoco TIMEOUT 600)
endif()
