# Board tests (board builds only: the top-level CMakeLists adds this folder when COOP_BOARD is set).
# Every image runs under qemu-system-arm -M mps2-an500 -nographic -semihosting -kernel <elf>.
find_program(COOP_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
set(run_qemu bash ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.sh ${COOP_QEMU_SYSTEM_ARM})

# The core symbol audit, with arm-none-eabi-nm on the board build of the core.
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/audit ${CMAKE_CURRENT_BINARY_DIR}/audit)

# coop-selftest: the core math checks on the target (tools/demo runs it too).
coop_add_board_image(coop-selftest
  SOURCES selftest/main.cpp selftest/check.cpp selftest/check_math.cpp selftest/check_rbf.cpp
  LIBS coop::core)
target_compile_options(coop-selftest PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(coop-selftest PRIVATE EIGEN_NO_MALLOC)
add_test(NAME coop_board_selftest
  COMMAND ${COOP_QEMU_SYSTEM_ARM} -M mps2-an500 -nographic -monitor none -serial none -semihosting
          -kernel $<TARGET_FILE:coop-selftest>)
set_tests_properties(coop_board_selftest PROPERTIES TIMEOUT 120 LABELS board
  PASS_REGULAR_EXPRESSION "coop-selftest: PASS" FAIL_REGULAR_EXPRESSION "FAIL|FAULT")

# The linked image holds no heap, exception, stdio or syscall code at all.
add_test(NAME coop_board_image_audit
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/audit/audit.sh --image ${CMAKE_NM} $<TARGET_FILE:coop-selftest>)
set_tests_properties(coop_board_image_audit PROPERTIES TIMEOUT 60 LABELS "board;audit")

# Start-up and platform behaviour: exit codes reach QEMU, faults are reported and fail.
coop_add_board_image(coop-exit-code-probe SOURCES probes/exit_code_probe.cpp)
add_test(NAME coop_board_exit_code
  COMMAND ${run_qemu} $<TARGET_FILE:coop-exit-code-probe> --expect-exit 3 --expect-output "returning 3")
coop_add_board_image(coop-fault-probe SOURCES probes/fault_probe.cpp)
add_test(NAME coop_board_fault_is_reported
  COMMAND ${run_qemu} $<TARGET_FILE:coop-fault-probe> --expect-exit 133
          --expect-output "coop board: FAULT BusFault")
coop_add_board_image(coop-stack-probe SOURCES probes/stack_probe.cpp)
add_test(NAME coop_board_stack_overflow_is_a_fault
  COMMAND ${run_qemu} $<TARGET_FILE:coop-stack-probe> --expect-exit 132
          --expect-output "coop board: FAULT stack overflow")
set_tests_properties(coop_board_exit_code coop_board_fault_is_reported coop_board_stack_overflow_is_a_fault
  PROPERTIES TIMEOUT 60 LABELS board)

# No heap: an image that allocates must fail to link, on the missing _sbrk.
coop_add_board_image(coop-heap-probe EXCLUDE_FROM_ALL SOURCES probes/heap_probe.cpp)
add_test(NAME coop_board_heap_is_link_error
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target coop-heap-probe)
set_tests_properties(coop_board_heap_is_link_error PROPERTIES TIMEOUT 120 LABELS board
  PASS_REGULAR_EXPRESSION "undefined reference to `_sbrk'")

# ---- coop-board: the whole controller on the board, timing, memory, host comparison ---------------------
# The portable simulation HAL (model plant, co-worker, simulation robot port; no heap, core rules) is
# built for the board too.
if(NOT TARGET coop_hal)
  add_subdirectory(${PROJECT_SOURCE_DIR}/hal ${PROJECT_BINARY_DIR}/hal)
endif()
# The scenario image (coop_board/), built in variants by compile definitions. 24 KiB of stack (the budget for
# the peak is 16 KiB, plus the guard band and headroom that shows an overrun of the budget instead of
# faulting): the rest of the 512 KiB goes to static data.
function(coop_add_scenario_image name)
  coop_add_board_image(${name}
    SOURCES coop_board/board_main.cpp coop_board/scenario.cpp
    LIBS coop::hal_sim coop::core)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  target_compile_definitions(${name} PRIVATE EIGEN_NO_MALLOC ${ARGN})
  target_link_options(${name} PRIVATE -Wl,--defsym=COOP_STACK_SIZE=24576)
endfunction()

# coop-board: the control cycle and the learning on the simulation's deterministic schedule in thread mode.
coop_add_scenario_image(coop-board)
# coop-board-firmware: the same scenario as firmware runs it: the control cycle in the SysTick interrupt,
# the learning (Controller::background_step) in thread mode in the time the interrupt leaves, wfi when idle.
# Its timing is deterministic under QEMU's icount (two runs, identical counts); its run differs from the
# host's schedule (the background gets more than one unit per period), so it is not compared with the host.
coop_add_scenario_image(coop-board-firmware COOP_BOARD_CONTROL_IN_INTERRUPT)
# coop-board-force: the same scenario in the force mode (K in N/m, the damping from the task inertia: the four
# 3 x 3 blocks of M_e and their modal damping on every tick); its timing only.
coop_add_scenario_image(coop-board-force COOP_BOARD_FORCE_MODE)

add_test(NAME coop_board_coop_image_audit
  COMMAND bash ${PROJECT_SOURCE_DIR}/tests/audit/audit.sh --image ${CMAKE_NM} $<TARGET_FILE:coop-board>)
set_tests_properties(coop_board_coop_image_audit PROPERTIES TIMEOUT 60 LABELS "board;audit")

# Memory budget from the map file, the ELF's symbols and the run's painted-stack high-water mark.
set(coop_board_out ${CMAKE_CURRENT_BINARY_DIR}/coop-board-run)
set(coop_board_memory_args ${CMAKE_SIZE} ${CMAKE_NM} $<TARGET_FILE:coop-board>
    $<TARGET_FILE_DIR:coop-board>/coop-board.map)

if(COOP_BOARD_MEMORY_MAP STREQUAL "mps2_an500")
  # Timing: run twice under QEMU -icount shift=0, identical instruction counts, worst ticks within the
  # budgets of the board's profile (platform/<board>/include/coop/platform/profile.h) (the image checks them; this checks it passed and both runs agree).
  add_test(NAME coop_board_timing
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_timing.sh ${COOP_QEMU_SYSTEM_ARM} $<TARGET_FILE:coop-board>
            ${coop_board_out})
  set_tests_properties(coop_board_timing PROPERTIES TIMEOUT 900 LABELS board FIXTURES_SETUP coop_board_run)
  add_test(NAME coop_board_memory
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memory_report.sh ${coop_board_memory_args} ${coop_board_out}/run1.txt)
  set_tests_properties(coop_board_memory PROPERTIES TIMEOUT 60 LABELS board FIXTURES_REQUIRED coop_board_run)

  add_test(NAME coop_board_force_timing
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_timing.sh ${COOP_QEMU_SYSTEM_ARM} $<TARGET_FILE:coop-board-force>
            ${CMAKE_CURRENT_BINARY_DIR}/coop-board-force-run)
  set_tests_properties(coop_board_force_timing PROPERTIES TIMEOUT 900 LABELS board)

  set(coop_board_firmware_out ${CMAKE_CURRENT_BINARY_DIR}/coop-board-firmware-run)
  add_test(NAME coop_board_firmware_timing
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_timing.sh ${COOP_QEMU_SYSTEM_ARM}
            $<TARGET_FILE:coop-board-firmware> ${coop_board_firmware_out})
  set_tests_properties(coop_board_firmware_timing PROPERTIES TIMEOUT 900 LABELS board
    FIXTURES_SETUP coop_board_firmware_run)
  add_test(NAME coop_board_firmware_memory
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memory_report.sh ${CMAKE_SIZE} ${CMAKE_NM} $<TARGET_FILE:coop-board-firmware>
            $<TARGET_FILE_DIR:coop-board-firmware>/coop-board-firmware.map ${coop_board_firmware_out}/run1.txt)
  set_tests_properties(coop_board_firmware_memory PROPERTIES TIMEOUT 60 LABELS board
    FIXTURES_REQUIRED coop_board_firmware_run)

  # The same scenario on the host (same sources, the host compiler; an ExternalProject of this build).
  include(ExternalProject)
  find_program(COOP_HOST_CXX NAMES c++ g++ REQUIRED)
  ExternalProject_Add(coop_board_host
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/host
    BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/host
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DCOOP_ROOT=${PROJECT_SOURCE_DIR} -DCMAKE_CXX_COMPILER=${COOP_HOST_CXX}
               -DCMAKE_DISABLE_FIND_PACKAGE_mujoco=ON
    BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target coop-board-host --parallel 2
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
  add_test(NAME coop_board_matches_host
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/compare_host_board.sh
            ${CMAKE_CURRENT_BINARY_DIR}/host/coop-board-host ${coop_board_out}/run1.txt)
  set_tests_properties(coop_board_matches_host PROPERTIES TIMEOUT 300 LABELS board FIXTURES_REQUIRED coop_board_run)
else()
  # A memory map QEMU cannot run (stm32h7): link and check the static budgets only.
  add_test(NAME coop_board_memory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/memory_report.sh ${coop_board_memory_args} -)
  set_tests_properties(coop_board_memory PROPERTIES TIMEOUT 60 LABELS board)
endif()
