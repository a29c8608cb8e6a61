# coop_tools_cli: strict command-line parsing shared by the programs in tools/ (a number with trailing
# characters, a sign where none is allowed, a value out of range or a missing value is an error that names
# the option; never a silent conversion).
add_library(coop_tools_cli STATIC cli.cpp)
target_include_directories(coop_tools_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(coop_tools_cli PUBLIC cxx_std_17)
target_compile_options(coop_tools_cli PRIVATE -Wall -Wextra -Wshadow -Werror)
