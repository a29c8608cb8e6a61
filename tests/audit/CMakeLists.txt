# Symbol audit of the core (docs/architecture.md). Runs in every build that has
# tests: host (nm) and board (arm-none-eabi-nm, via tests/board). CMAKE_NM is the build's nm.
#  - coop_audit_core: the compiled core library references no heap, exception, RTTI, stdio, file,
#    socket, clock, thread or process symbol.
#  - coop_audit_catches_violation: the same audit, run on a deliberately bad translation unit built
#    with the same core rules, must FAIL and name the violations it contains.
set(COOP_AUDIT_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/audit.sh)

add_library(coop_audit_bad STATIC ${CMAKE_CURRENT_LIST_DIR}/bad_heap_and_stdio.cpp)
target_link_libraries(coop_audit_bad PRIVATE coop::core)
coop_apply_core_rules(coop_audit_bad)

# The audit judges optimised code, as it ships (host Release, board). An unoptimised Debug build keeps
# Eigen's never-taken heap fallbacks (e.g. the blocking workspace of its generic triangular kernels,
# which fixed sizes always put on the stack) as references; there EIGEN_NO_MALLOC asserts at run time
# instead, under the sanitizers, that they are never taken.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_test(NAME coop_audit_core
    COMMAND bash ${COOP_AUDIT_SCRIPT} ${CMAKE_NM} $<TARGET_FILE:coop_core>)
  set_tests_properties(coop_audit_core PROPERTIES TIMEOUT 60 LABELS audit)
endif()
# operator new takes std::size_t: unsigned long (m) on the 64-bit host, unsigned int (j) on the board.
if(CMAKE_SIZEOF_VOID_P EQUAL 4)
  set(size_t_code j)
else()
  set(size_t_code m)
endif()
add_test(NAME coop_audit_catches_violation
  COMMAND bash ${COOP_AUDIT_SCRIPT} --expect-violation _Zna${size_t_code},_ZdaPv,_Znw${size_t_code},malloc,free,printf
          ${CMAKE_NM} $<TARGET_FILE:coop_audit_bad>)
set_tests_properties(coop_audit_catches_violation PROPERTIES TIMEOUT 60 LABELS audit)

# The layer rules on the sources (docs/architecture.md): core includes no hal/platform/tools header, hal
# none of tools, platform none of core or hal, and no hal/platform target links a tools target; the
# self-test runs the same check on a small tree with one violation of each kind, which must be reported.
if(NOT TEST coop_audit_include_rules)
  add_test(NAME coop_audit_include_rules COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/include_rules.sh ${PROJECT_SOURCE_DIR})
  add_test(NAME coop_audit_include_rules_catches_violation
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/include_rules.sh --self-test)
  set_tests_properties(coop_audit_include_rules coop_audit_include_rules_catches_violation
    PROPERTIES TIMEOUT 60 LABELS audit)
endif()

# Controller::tick stays a dispatcher of the per-state steps (docs/controller.md): at most 60 lines.
if(NOT TEST coop_audit_tick_dispatcher)
  add_test(NAME coop_audit_tick_dispatcher COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/dispatcher_length.sh ${PROJECT_SOURCE_DIR} 60)
  add_test(NAME coop_audit_tick_dispatcher_catches_violation
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/dispatcher_length.sh --self-test)
  set_tests_properties(coop_audit_tick_dispatcher coop_audit_tick_dispatcher_catches_violation
    PROPERTIES TIMEOUT 60 LABELS audit)
endif()
