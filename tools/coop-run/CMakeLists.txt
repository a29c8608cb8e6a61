# coop-run's configuration (run_config.hpp): one JSON file, validated whole before anything opens or moves
# (docs/deployment-config.md). The program that uses it drives the real robots.
find_package(nlohmann_json 3 REQUIRED)
add_library(coop_run_config STATIC run_config.cpp)
target_include_directories(coop_run_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coop_run_config PUBLIC coop::core nlohmann_json::nlohmann_json)
target_compile_options(coop_run_config PRIVATE -Wall -Wextra -Wshadow -Werror)
