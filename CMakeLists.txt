cmake_minimum_required(VERSION 3.25)
project(coop VERSION 0.1.0 LANGUAGES C CXX ASM)

# Host builds: the library, HAL, POSIX platform, tests, tools and benchmarks.
# Board builds (toolchain file sets COOP_BOARD): the library and the board images.
option(COOP_BUILD_TESTS "Build the CppUTest suites" ON)
option(COOP_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
set(COOP_BOARD "" CACHE STRING "Board to build images for (empty: host build)")
set(COOP_SANITIZERS "" CACHE STRING "Host builds only: -fsanitize list, e.g. address,undefined (preset host-debug)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Host builds: position-independent code, so the installed static libraries also link into a user's
# shared library (e.g. a plugin). Board images are linked at fixed addresses and stay non-PIC.
if(NOT COOP_BOARD)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Sanitizers apply to everything of a host build (core, tests, tools), so a finding fails its test.
# UBSan's vptr check is off: it needs the typeinfo of every polymorphic class, and the core is built
# without RTTI (a test calling a core class with virtual functions would not link). With AddressSanitizer
# on, UBSan's null, object-size and pointer-overflow checks are off too: AddressSanitizer reports a null
# access (SEGV on unknown address 0x0, with its stack) and every out-of-bounds access of an object, and
# these three checks on every inlined Eigen access cost 17 % of the sanitizer build's compile time.
# UBSan's alignment check stays: a misaligned fixed-size Eigen object is a real risk nothing else finds.
if(COOP_SANITIZERS)
  if(COOP_BOARD)
    message(FATAL_ERROR "COOP_SANITIZERS is for host builds only")
  endif()
  set(coop_ubsan_off vptr)
  if(COOP_SANITIZERS MATCHES "address" AND COOP_SANITIZERS MATCHES "undefined")
    set(coop_ubsan_off vptr,null,object-size,pointer-overflow)
  endif()
  add_compile_options(-fsanitize=${COOP_SANITIZERS} -fno-sanitize=${coop_ubsan_off} -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${COOP_SANITIZERS})
endif()

add_subdirectory(core)

if(COOP_BOARD)
  add_subdirectory(platform)
  if(COOP_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests/board)
  endif()
else()
  add_subdirectory(hal)
  add_subdirectory(platform)
  add_subdirectory(tools)
  if(COOP_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()

include(tools/cmake/CoopInstall.cmake)
