# coop::hal_cia402: the CiA 402 drive profile (state machine, process image, scaling) and the robot port over
# any ProcessDataLink (docs/fieldbus.md). Portable: no heap, core rules, board-compilable.
include(CoopCoreRules)
add_library(coop_hal_cia402 STATIC src/drive.cpp src/process_image.cpp src/scaling.cpp src/cia402_port.cpp)
add_library(coop::hal_cia402 ALIAS coop_hal_cia402)
target_link_libraries(coop_hal_cia402 PUBLIC coop::hal)
coop_apply_core_rules(coop_hal_cia402)

if(NOT COOP_BOARD)
  # CLOCK_MONOTONIC as the links' MonotonicClock (coop/hal/cia402/posix/monotonic_clock.hpp).
  add_library(coop_hal_cia402_posix INTERFACE)
  add_library(coop::hal_cia402_posix ALIAS coop_hal_cia402_posix)
  target_link_libraries(coop_hal_cia402_posix INTERFACE coop::hal_cia402 coop::platform_posix)
endif()
