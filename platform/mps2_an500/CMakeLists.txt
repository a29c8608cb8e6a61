# mps2-an500 board (Cortex-M7 + FPv5-D16; QEMU machine mps2-an500): startup, semihosting console,
# and coop_add_board_image(), which links a bare-metal image with linker/mps2_an500.ld.
#
# The platform is an OBJECT library so the vector table and handlers are always linked (a static
# archive member nothing references would be dropped).
add_library(coop_platform OBJECT startup.c console.c)
add_library(coop::platform ALIAS coop_platform)
target_include_directories(coop_platform PUBLIC ${PROJECT_SOURCE_DIR}/platform/include)
target_compile_definitions(coop_platform PUBLIC COOP_BOARD_MPS2_AN500)
set_target_properties(coop_platform PROPERTIES C_STANDARD 11 C_EXTENSIONS ON)
target_compile_options(coop_platform PRIVATE -Wall -Wextra -Werror)

set(COOP_BOARD_LINKER_SCRIPT ${PROJECT_SOURCE_DIR}/linker/mps2_an500.ld CACHE INTERNAL "")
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
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${COOP_BOARD_LINKER_SCRIPT})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} coop::platform)
  target_link_options(${name} PRIVATE
    -nostartfiles
    -T${COOP_BOARD_LINKER_SCRIPT}
    -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    -Wl,--gc-sections
    -Wl,--no-warn-rwx-segments)
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DSIZE_TOOL=${CMAKE_SIZE} -DIMAGE=$<TARGET_FILE:${name}>
            -P ${PROJECT_SOURCE_DIR}/cmake/CoopImageSize.cmake
    VERBATIM)
endfunction()
