# Benchmarks (Google Benchmark), built when COOP_BUILD_BENCHMARKS is ON (preset `bench`, run by
# tools/bench). Every tools/benchmarks/*.cpp goes into ONE executable, coop_bench, with the main in
# support/main.cpp. Naming convention for comparisons against a peer: see README.md.
if(NOT COOP_BUILD_BENCHMARKS)
  return()
endif()

find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(mujoco REQUIRED)

file(GLOB COOP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(coop_bench ${COOP_BENCH_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/support/main.cpp)
target_include_directories(coop_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(coop_bench PRIVATE coop::core benchmark::benchmark ${orocos_kdl_LIBRARIES} mujoco::mujoco
  Eigen3::Eigen)
# What the benchmarks measure, from hal/ (configured before tools/) and from the simulated far sides in
# tools/ (coop_cia402_drive_sim, defined in a sibling folder; target names resolve at generation).
target_link_libraries(coop_bench PRIVATE coop::hal_sim coop::hal_mujoco coop::hal_fri coop::hal_fri_posix
  coop_cia402_drive_sim)
target_compile_options(coop_bench PRIVATE -Wall -Wextra)
