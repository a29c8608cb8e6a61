# The fieldbus HAL libraries (hal/cia402, hal/can, hal/ethercat) are added here until hal/CMakeLists.txt
# adds them itself (add_subdirectory(cia402) for host and board, can/ethercat for host): each folder is
# guarded, so adding it there as well is harmless.
foreach(coop_fieldbus_dir cia402 can ethercat)
  if(EXISTS ${PROJECT_SOURCE_DIR}/hal/${coop_fieldbus_dir}/CMakeLists.txt AND NOT TARGET coop_hal_${coop_fieldbus_dir})
    add_subdirectory(${PROJECT_SOURCE_DIR}/hal/${coop_fieldbus_dir} ${CMAKE_BINARY_DIR}/hal/${coop_fieldbus_dir})
  endif()
endforeach()
