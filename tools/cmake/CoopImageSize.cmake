# cmake -DSIZE_TOOL=<arm-none-eabi-size> -DIMAGE=<image.elf> -P CoopImageSize.cmake
# Prints a board image's flash and RAM use (POST_BUILD step of coop_add_board_image), from the
# section sizes of `size -A`: flash = everything loaded (code, constants, tables, .data's initial
# values, hot code copied to ITCM); RAM = .stack + .dtcm_data + .dtcm_bss + .data + .buffers + .bss (the
# whole static footprint; there is no heap). Sections: linker/coop_sections.ld.
execute_process(COMMAND ${SIZE_TOOL} -B -d ${IMAGE} RESULT_VARIABLE rc)
execute_process(COMMAND ${SIZE_TOOL} -A -d ${IMAGE} OUTPUT_VARIABLE sections RESULT_VARIABLE rc2)
if(rc OR rc2)
  message(FATAL_ERROR "size failed on ${IMAGE}")
endif()
set(flash 0)
foreach(s IN ITEMS vectors text rodata ARM.extab ARM.exidx preinit_array init_array fini_array itcm_text dtcm_data dtcm_bss data stack buffers sim bss)
  set(size_${s} 0)
endforeach()
string(REPLACE "\n" ";" lines "${sections}")
foreach(line IN LISTS lines)
  if(line MATCHES "^\\.([A-Za-z_.]+)[ \t]+([0-9]+)[ \t]+([0-9]+)")
    set(size_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
  endif()
endforeach()
math(EXPR flash "${size_vectors} + ${size_text} + ${size_rodata} + ${size_ARM.extab} + ${size_ARM.exidx} + ${size_preinit_array} + ${size_init_array} + ${size_fini_array} + ${size_itcm_text} + ${size_dtcm_data} + ${size_data}")
math(EXPR ram "${size_stack} + ${size_dtcm_data} + ${size_dtcm_bss} + ${size_data} + ${size_buffers} + ${size_sim} + ${size_bss}")
math(EXPR flash_kib "(${flash} + 1023) / 1024")
math(EXPR ram_kib "(${ram} + 1023) / 1024")
get_filename_component(image_name ${IMAGE} NAME)
message("${image_name}: flash ${flash} bytes (${flash_kib} KiB of 4096), RAM ${ram} bytes (${ram_kib} KiB of 4096) = stack ${size_stack} + dtcm ${size_dtcm_data}+${size_dtcm_bss} + data ${size_data} + buffers ${size_buffers} + sim ${size_sim} + bss ${size_bss}; no heap")
