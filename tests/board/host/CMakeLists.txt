# The host side of the host-vs-board comparison: the coop-board scenario built for the host
# from the same sources as the board image. Configured and built by tests/board/CMakeLists.txt as an
# ExternalProject of the board build (the board build's compiler is the cross compiler; this one is the
# host's), Release like the host preset; only the target coop-board-host is built.
cmake_minimum_required(VERSION 3.25)
project(coop_board_host LANGUAGES CXX)
if(NOT COOP_ROOT)
  message(FATAL_ERROR "COOP_ROOT: the coop source tree")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH ${COOP_ROOT}/tools/cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(${COOP_ROOT}/core ${CMAKE_BINARY_DIR}/core)
# The portable simulation HAL, from the same sources as coop::hal (hal/CMakeLists.txt also brings the
# transports and their POSIX carriers, which this comparison does not need).
include(CoopCoreRules)
add_library(coop_board_host_sim STATIC ${COOP_ROOT}/hal/src/robot_port.cpp ${COOP_ROOT}/hal/src/control_cycle.cpp ${COOP_ROOT}/hal/sim/coworker.cpp
  ${COOP_ROOT}/hal/sim/scene.cpp ${COOP_ROOT}/hal/sim/sim_robot_port.cpp ${COOP_ROOT}/hal/sim/model_plant.cpp)
target_include_directories(coop_board_host_sim PUBLIC ${COOP_ROOT}/hal/include)
target_link_libraries(coop_board_host_sim PUBLIC coop::core)
coop_apply_core_rules(coop_board_host_sim)
add_library(coop_board_host_console STATIC ${COOP_ROOT}/platform/posix/console_posix.cpp)
target_include_directories(coop_board_host_console PUBLIC ${COOP_ROOT}/platform/include)

add_executable(coop-board-host ${COOP_ROOT}/tests/board/coop_board/host_main.cpp
  ${COOP_ROOT}/tests/board/coop_board/scenario.cpp)
target_link_libraries(coop-board-host PRIVATE coop_board_host_sim coop_board_host_console)
target_compile_options(coop-board-host PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(coop-board-host PRIVATE EIGEN_NO_MALLOC)
