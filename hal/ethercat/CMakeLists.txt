# coop::hal_ethercat: the EtherCAT-style process-data frame codec and EthercatLink (portable, no heap, core
# rules). coop::hal_ethercat_posix: UDP (port 34980) and AF_PACKET carriers, host only (docs/fieldbus.md).
include(CoopCoreRules)
add_library(coop_hal_ethercat STATIC src/ethercat.cpp)
add_library(coop::hal_ethercat ALIAS coop_hal_ethercat)
target_link_libraries(coop_hal_ethercat PUBLIC coop::hal_cia402)
coop_apply_core_rules(coop_hal_ethercat)

if(NOT COOP_BOARD)
  add_library(coop_hal_ethercat_posix STATIC posix/socket_carriers.cpp)
  add_library(coop::hal_ethercat_posix ALIAS coop_hal_ethercat_posix)
  target_link_libraries(coop_hal_ethercat_posix PUBLIC coop::hal_ethercat coop::hal_cia402_posix)
  target_compile_options(coop_hal_ethercat_posix PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Werror)
endif()
