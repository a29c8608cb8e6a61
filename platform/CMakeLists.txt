# Per-target code, picked by COOP_BOARD: empty = the POSIX host (platform/posix), otherwise the
# folder of that name (platform/mps2_an500 for the Cortex-M7 board). Each provides the target
# coop::platform implementing platform/include/coop/platform/console.h.
if(COOP_BOARD)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${COOP_BOARD}/CMakeLists.txt)
    message(FATAL_ERROR "COOP_BOARD=${COOP_BOARD}: no platform/${COOP_BOARD}")
  endif()
  add_subdirectory(${COOP_BOARD})
else()
  add_subdirectory(posix)
endif()
