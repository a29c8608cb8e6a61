# coop::core: the algorithms. No heap, no exceptions, no RTTI, fixed-size Eigen, no OS.
# Every translation unit under core/src is part of it (the glob re-runs at build time).
file(GLOB_RECURSE COOP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

add_library(coop_core STATIC ${COOP_CORE_SOURCES})
add_library(coop::core ALIAS coop_core)
set_target_properties(coop_core PROPERTIES OUTPUT_NAME coop_core EXPORT_NAME core)

target_include_directories(coop_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(coop_core PUBLIC Eigen3::Eigen)
target_compile_features(coop_core PUBLIC cxx_std_17)

# The core's rules, for every build of it (host, sanitizers, board).
include(CoopCoreRules)
coop_apply_core_rules(coop_core)
