# fri-robot-sim: the emulated KUKA controller (KRC) of both arms for FRI (docs/fri.md).
#  coop_fri_krc     the emulator (portable core + lock-step link) and its real-time UDP driver
#  fri-robot-sim    the program

add_library(coop_fri_krc STATIC krc_emulator.cpp krc_udp.cpp stepped_udp_transport.cpp)
target_include_directories(coop_fri_krc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coop_fri_krc PUBLIC coop::hal_fri coop::hal_fri_posix coop::hal_sim)
target_compile_options(coop_fri_krc PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)

add_executable(fri-robot-sim main.cpp)
target_link_libraries(fri-robot-sim PRIVATE coop_fri_krc coop_tools_cli)
target_compile_options(fri-robot-sim PRIVATE -Wall -Wextra -Werror)
if(TARGET coop_hal_mujoco)
  target_link_libraries(fri-robot-sim PRIVATE coop::hal_mujoco)
  target_compile_definitions(fri-robot-sim PRIVATE COOP_FRI_SIM_MUJOCO)
endif()
# Scripted sessions (tools/scripted-session): the person of a coop-sim scenario on this plant, an operator who
# drives coop-run; with coop-sim's library (nlohmann-json), which the session library builds on.
if(TARGET coop_experiment)
  target_link_libraries(fri-robot-sim PRIVATE coop_scripted_session)
  target_compile_definitions(fri-robot-sim PRIVATE COOP_FRI_SIM_SESSION)
endif()
install(TARGETS fri-robot-sim RUNTIME DESTINATION bin)

# fri-latency: loopback round-trip latency distribution at 1 kHz (docs/fri.md, "Benchmarks")
# (a benchmark: not in the sanitizer build)
if(NOT COOP_SANITIZERS)
  add_executable(fri-latency latency.cpp)
  target_link_libraries(fri-latency PRIVATE coop_fri_krc)
  target_compile_options(fri-latency PRIVATE -Wall -Wextra -Werror)
endif()
