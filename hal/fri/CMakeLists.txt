# FRI transport (docs/fri.md).
#  coop::hal_fri        portable, no heap, core rules: codec, supervision, the FRI robot port (host and board)
#  coop::hal_fri_posix  the POSIX UDP transport (host only)
include(CoopCoreRules)

add_library(coop_hal_fri STATIC src/fri_codec.cpp src/fri_supervisor.cpp src/fri_robot_port.cpp)
add_library(coop::hal_fri ALIAS coop_hal_fri)
# FriRobotPort is a hal::RobotPort (coop/hal/robot_port.hpp): coop::hal brings its headers and the core.
target_link_libraries(coop_hal_fri PUBLIC coop::hal)
coop_apply_core_rules(coop_hal_fri)

if(NOT COOP_BOARD)
  add_library(coop_hal_fri_posix STATIC posix/fri_udp_transport.cpp)
  add_library(coop::hal_fri_posix ALIAS coop_hal_fri_posix)
  target_link_libraries(coop_hal_fri_posix PUBLIC coop::hal_fri)
  target_compile_options(coop_hal_fri_posix PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
endif()
