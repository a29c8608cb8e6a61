# hal: the robot port and its transports (docs/robot-port.md, docs/simulation.md).
#
#  coop::hal         portable, no heap, core rules: the robot-port interface, the simulation robot port,
#                    the scene, the model-based plant and the simulated co-worker (host and board)
#  coop::hal_mujoco  the MuJoCo plant (host only; Debian libmujoco-dev)
include(CoopCoreRules)

add_library(coop_hal STATIC
  src/robot_port.cpp
  sim/coworker.cpp
  sim/scene.cpp
  sim/sim_robot_port.cpp
  sim/model_plant.cpp)
add_library(coop::hal ALIAS coop_hal)
target_include_directories(coop_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coop_hal PUBLIC coop::core)
coop_apply_core_rules(coop_hal)

if(NOT COOP_BOARD)
  find_package(mujoco QUIET)
  if(mujoco_FOUND)
    add_library(coop_hal_mujoco STATIC sim/mujoco_plant.cpp sim/mujoco_scene.cpp)
    add_library(coop::hal_mujoco ALIAS coop_hal_mujoco)
    # The arm bodies come from the core's MJCF writer (tools/mjcf, target coop_mjcf).
    target_link_libraries(coop_hal_mujoco PUBLIC coop::hal coop_mjcf mujoco::mujoco)
    target_compile_options(coop_hal_mujoco PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
  else()
    message(STATUS "coop: MuJoCo not found (libmujoco-dev, libqhull-dev): no MuJoCo plant")
  endif()
endif()

# tools/benchmarks/bench_sim.cpp needs the HAL in coop_bench, which tools/ defines after this folder:
# link it once the whole project is configured.
function(coop_hal_link_bench)
  if(TARGET coop_bench)
    target_link_libraries(coop_bench PRIVATE coop::hal)
    if(TARGET coop_hal_mujoco)
      target_link_libraries(coop_bench PRIVATE coop::hal_mujoco)
    endif()
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL coop_hal_link_bench)

# Transports (docs/fri.md, docs/fieldbus.md). The CiA 402 layer is portable (host and board); the CAN and
# EtherCAT folders build their portable codecs for both and their POSIX carriers on the host only.
foreach(coop_transport_dir fri cia402 can ethercat)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${coop_transport_dir}/CMakeLists.txt AND NOT TARGET coop_hal_${coop_transport_dir})
    add_subdirectory(${coop_transport_dir})
  endif()
endforeach()
