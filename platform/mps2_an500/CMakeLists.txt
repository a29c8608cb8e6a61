# mps2-an500 board (Cortex-M7 + FPv5-D16; QEMU machine mps2-an500): startup, semihosting console,
# and coop_add_board_image(), which links a bare-metal image with linker/mps2_an500.ld.
#
# The platform is an OBJECT library so the vector table and handlers are always linked (a static
# archive member nothing references would be dropped).
add_library(coop_platform OBJECT startup.c console.c timer.c)
add_library(coop::platform ALIAS coop_platform)
target_include_directories(coop_platform PUBLIC ${PROJECT_SOURCE_DIR}/platform/include
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(coop_platform PUBLIC COOP_BOARD_MPS2_AN500)
set_target_properties(coop_platform PROPERTIES C_STANDARD 11 C_EXTENSIONS ON)
target_compile_options(coop_platform PRIVATE -Wall -Wextra -Werror)

# The memory map: linker/<COOP_BOARD_MEMORY_MAP>.ld (mps2_an500: runs under QEMU; stm32h7: an STM32H743-class
# board, preset board-h7, links and is size-checked only). Both include linker/coop_sections.ld.
set(COOP_BOARD_MEMORY_MAP mps2_an500 CACHE STRING "Board memory map: linker/<map>.ld (mps2_an500 | stm32h7)")
set_property(CACHE COOP_BOARD_MEMORY_MAP PROPERTY STRINGS mps2_an500 stm32h7)
if(NOT EXISTS ${PROJECT_SOURCE_DIR}/linker/${COOP_BOARD_MEMORY_MAP}.ld)
  message(FATAL_ERROR "COOP_BOARD_MEMORY_MAP=${COOP_BOARD_MEMORY_MAP}: no linker/${COOP_BOARD_MEMORY_MAP}.ld")
endif()
set(COOP_BOARD_LINKER_SCRIPT ${PROJECT_SOURCE_DIR}/linker/${COOP_BOARD_MEMORY_MAP}.ld CACHE INTERNAL "")
if(COOP_BOARD_MEMORY_MAP STREQUAL "stm32h7")
  target_compile_definitions(coop_platform PUBLIC COOP_BOARD_CORE_CLOCK_HZ=480000000u)  # SysTick on the 480 MHz core clock
endif()
set(COOP_BOARD_QEMU_MACHINE mps2-an500 CACHE INTERNAL "")

# coop_add_board_image(<name> SOURCES ... [LIBS ...] [EXCLUDE_FROM_ALL])
# Links <name>.elf with no start files, no syscalls and no heap (any allocation: "undefined reference
# to `_sbrk'"), writes <name>.map next to it and prints its flash and RAM use after every link.
function(coop_add_board_image name)
  cmake_parse_arguments(ARG "EXCLUDE_FROM_ALL" "" "SOURCES;LIBS" ${ARGN})
  if(ARG_EXCLUDE_FROM_ALL)
    add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  else()
    add_executable(${name} ${ARG_SOURCES})
  endif()
  set_target_properties(${name} PROPERTIES SUFFIX .elf
    LINK_DEPENDS "${COOP_BOARD_LINKER_SCRIPT};${PROJECT_SOURCE_DIR}/linker/coop_sections.ld")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} coop::platform)
  target_link_options(${name} PRIVATE
    -nostartfiles
    -L${PROJECT_SOURCE_DIR}/linker
    -T${COOP_BOARD_LINKER_SCRIPT}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    -Wl,--gc-sections
    -Wl,--no-warn-rwx-segments)
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DSIZE_TOOL=${CMAKE_SIZE} -DIMAGE=$<TARGET_FILE:${name}>
            -P ${PROJECT_SOURCE_DIR}/tools/cmake/CoopImageSize.cmake
    VERBATIM)
endfunction()
