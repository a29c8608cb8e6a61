# Board tests (board builds only: the top-level CMakeLists adds this folder when COOP_BOARD is set).
# Every image runs under qemu-system-arm -M mps2-an500 -nographic -semihosting -kernel <elf>.
find_program(COOP_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
set(run_qemu bash ${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.sh ${COOP_QEMU_SYSTEM_ARM})

# The core symbol audit, now with arm-none-eabi-nm on the board build of the core.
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
set_tests_properties(coop_board_exit_code coop_board_fault_is_reported PROPERTIES TIMEOUT 60 LABELS board)

# No heap: an image that allocates must fail to link, on the missing _sbrk.
coop_add_board_image(coop-heap-probe EXCLUDE_FROM_ALL SOURCES probes/heap_probe.cpp)
add_test(NAME coop_board_heap_is_link_error
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target coop-heap-probe)
set_tests_properties(coop_board_heap_is_link_error PROPERTIES TIMEOUT 120 LABELS board
  PASS_REGULAR_EXPRESSION "undefined reference to `_sbrk'")
