# coop_run_log: the per-phase CSV files and summary.json that tools/plot reads, written alike by coop-sim
# (the simulated experiment) and coop-run (the real robots): one row format, one header.
add_library(coop_run_log STATIC run_log.cpp)
target_include_directories(coop_run_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coop_run_log PUBLIC coop::core)
target_compile_options(coop_run_log PRIVATE -Wall -Wextra -Wshadow -Werror)
