# hal: the robot port and its transports (docs/robot-port.md), and the simulation (docs/simulation.md).
#
#  coop::hal         the robot-port interface and what every transport shares (portable, no heap, core
#                    rules; host and board): what firmware links
#  coop::hal_sim     the simulation: plants (model-based), scene, simulated co-worker, simulation robot port
#                    (portable, no heap, core rules; host and the board's simulated-world images). Never
#                    part of firmware that drives a real robot.
#  coop::hal_mjcf    MJCF (MuJoCo XML) of the arms and the scene from the model's parameters (host)
#  coop::hal_mujoco  the MuJoCo plant (host only; Debian libmujoco-dev)
include(CoopCoreRules)

add_library(coop_hal STATIC src/robot_port.cpp src/control_cycle.cpp)
add_library(coop::hal ALIAS coop_hal)
target_include_directories(coop_hal PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(coop_hal PUBLIC coop::core)
coop_apply_core_rules(coop_hal)

add_library(coop_hal_sim STATIC sim/coworker.cpp sim/scene.cpp sim/sim_robot_port.cpp sim/model_plant.cpp)
add_library(coop::hal_sim ALIAS coop_hal_sim)
target_link_libraries(coop_hal_sim PUBLIC coop::hal)
coop_apply_core_rules(coop_hal_sim)

if(NOT COOP_BOARD)
  add_library(coop_hal_mjcf STATIC sim/mjcf_writer.cpp)
  add_library(coop::hal_mjcf ALIAS coop_hal_mjcf)
  target_link_libraries(coop_hal_mjcf PUBLIC coop::core)
  target_include_directories(coop_hal_mjcf PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_compile_options(coop_hal_mjcf PRIVATE -Wall -Wextra -Wshadow -Werror)

  # The porting layer's POSIX services as hal interfaces: the clocks (coop/hal/posix/periodic_pacer.hpp), a
  # skill in a file (coop/hal/posix/skill_file.hpp) and the 1 kHz loop of a host program on its real-time
  # thread (coop/hal/posix/real_time_loop.hpp).
  add_library(coop_hal_posix STATIC posix/skill_file.cpp posix/real_time_loop.cpp)
  add_library(coop::hal_posix ALIAS coop_hal_posix)
  target_link_libraries(coop_hal_posix PUBLIC coop::hal coop::platform_posix)
  target_compile_options(coop_hal_posix PRIVATE -Wall -Wextra -Wshadow -Werror)

  find_package(mujoco QUIET)
  if(mujoco_FOUND)
    add_library(coop_hal_mujoco STATIC sim/mujoco_plant.cpp sim/mujoco_scene.cpp)
    add_library(coop::hal_mujoco ALIAS coop_hal_mujoco)
    target_link_libraries(coop_hal_mujoco PUBLIC coop::hal_sim coop::hal_mjcf mujoco::mujoco)
    target_compile_options(coop_hal_mujoco PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
  else()
    message(STATUS "coop: MuJoCo not found (libmujoco-dev, libqhull-dev): no MuJoCo plant")
  endif()
endif()

# Transports (docs/fri.md, docs/fieldbus.md). The CiA 402 layer is portable (host and board); the CAN and
# EtherCAT folders build their portable codecs for both and their POSIX carriers on the host only.
foreach(coop_transport_dir fri cia402 can ethercat)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${coop_transport_dir}/CMakeLists.txt AND NOT TARGET coop_hal_${coop_transport_dir})
    add_subdirectory(${coop_transport_dir})
  endif()
endforeach()
