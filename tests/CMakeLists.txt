# Host test suites (CppUTest under CTest). Each folder below with a CMakeLists.txt is one area;
# it calls coop_add_test(<name> SOURCES ... [LIBS ...]) for each suite.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)

add_library(coop_test_main STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/main.cpp)
target_link_libraries(coop_test_main PUBLIC PkgConfig::CPPUTEST)
target_include_directories(coop_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
# CppUTest's new/malloc macros clash with placement new in Eigen and the peers: leak macros off.
target_compile_definitions(coop_test_main PUBLIC CPPUTEST_MEM_LEAK_DETECTION_DISABLED)

function(coop_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE coop::core coop_test_main ${ARG_LIBS})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name} COMMAND ${name} -c)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

file(GLOB COOP_TEST_AREAS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${COOP_TEST_AREAS})
  get_filename_component(area_name ${area} NAME)
  if(IS_DIRECTORY ${area} AND EXISTS ${area}/CMakeLists.txt AND NOT area_name STREQUAL "board")
    add_subdirectory(${area})
  endif()
endforeach()
