# The scripted session (coop/tools/scripted_session.hpp): the simulated person on a simulator's plant and the
# operator who drives coop-run through its control socket, from a coop-sim scenario file. The simulators
# (fri-robot-sim, coop-cia402-drive-sim) link it for coop-run's end-to-end runs.
if(NOT TARGET coop_experiment OR NOT TARGET coop_platform_posix)
  return()
endif()
add_library(coop_scripted_session STATIC scripted_session.cpp)
target_include_directories(coop_scripted_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coop_scripted_session PUBLIC coop_experiment coop::platform_posix coop_tools_cli)
target_compile_options(coop_scripted_session PRIVATE -Wall -Wextra -Wshadow -Werror)
# The drive simulator's folder comes before coop-sim's: its link to the session library is made here.
if(TARGET coop-cia402-drive-sim)
  target_link_libraries(coop-cia402-drive-sim PRIVATE coop_scripted_session)
  target_compile_definitions(coop-cia402-drive-sim PRIVATE COOP_DRIVE_SIM_SESSION)
endif()
