# The fieldbus HAL libraries (hal/cia402, hal/can, hal/ethercat) are added here until hal/CMakeLists.txt
# adds them itself (add_subdirectory(cia402) for host and board, can/ethercat for host): each folder is
# guarded, so adding it there as well is harmless.
foreach(coop_fieldbus_dir cia402 can ethercat)
  if(EXISTS ${PROJECT_SOURCE_DIR}/hal/${coop_fieldbus_dir}/CMakeLists.txt AND NOT TARGET coop_hal_${coop_fieldbus_dir})
    add_subdirectory(${PROJECT_SOURCE_DIR}/hal/${coop_fieldbus_dir} ${CMAKE_BINARY_DIR}/hal/${coop_fieldbus_dir})
  endif()
endforeach()

# The simulated drives (library for the tests and the benchmark, program for users).
if(TARGET coop_hal_can_posix AND TARGET coop_hal_ethercat_posix)
  add_library(coop_cia402_drive_sim STATIC cia402_drive_sim.cpp lockstep.cpp)
  target_include_directories(coop_cia402_drive_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(coop_cia402_drive_sim PUBLIC coop::hal coop::hal_can_posix coop::hal_ethercat_posix)
  target_compile_options(coop_cia402_drive_sim PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
endif()
if(TARGET coop_cia402_drive_sim AND TARGET coop_platform_posix)
  add_executable(coop-cia402-drive-sim main.cpp)
  target_link_libraries(coop-cia402-drive-sim PRIVATE coop_cia402_drive_sim coop::platform_posix)
  target_compile_options(coop-cia402-drive-sim PRIVATE -Wall -Wextra -Werror)
endif()

# tools/benchmarks/bench_fieldbus.cpp needs the fieldbus HAL and the simulated drives in coop_bench, which is
# defined after this folder (tools/ is globbed in order): link them once the project is configured.
function(coop_fieldbus_link_bench)
  if(TARGET coop_bench AND TARGET coop_cia402_drive_sim)
    target_link_libraries(coop_bench PRIVATE coop_cia402_drive_sim)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL coop_fieldbus_link_bench)
