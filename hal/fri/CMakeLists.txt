# FRI transport (docs/fri.md).
#  coop::hal_fri        portable, no heap, core rules: codec, supervision, the FRI robot port (host and board)
#  coop::hal_fri_posix  the POSIX UDP transport (host only)
# hal/CMakeLists.txt adds this folder; tools/fri-robot-sim and tests/fri add it too when it has not
# (guarded by the target), so it builds either way.
include(CoopCoreRules)

add_library(coop_hal_fri STATIC fri_codec.cpp fri_supervisor.cpp fri_robot_port.cpp)
add_library(coop::hal_fri ALIAS coop_hal_fri)
target_include_directories(coop_hal_fri PUBLIC ${PROJECT_SOURCE_DIR}/hal/include)
target_link_libraries(coop_hal_fri PUBLIC coop::core)
coop_apply_core_rules(coop_hal_fri)

if(NOT COOP_BOARD)
  add_library(coop_hal_fri_posix STATIC posix/fri_udp_transport.cpp)
  add_library(coop::hal_fri_posix ALIAS coop_hal_fri_posix)
  target_link_libraries(coop_hal_fri_posix PUBLIC coop::hal_fri)
  target_compile_options(coop_hal_fri_posix PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)

  # tools/benchmarks/bench_fri.cpp: link once coop_bench exists (tools/ is configured after hal/).
  function(coop_hal_fri_link_bench)
    if(TARGET coop_bench)
      target_link_libraries(coop_bench PRIVATE coop::hal_fri coop::hal_fri_posix)
    endif()
  endfunction()
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL coop_hal_fri_link_bench)
endif()
