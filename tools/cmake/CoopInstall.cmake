# cmake --install: headers, libraries, a CMake package with components, a pkg-config file, the licence.
#
#   find_package(coop 0.1 REQUIRED COMPONENTS fri posix)   ->  coop::hal_fri, coop::hal_fri_posix, ...
#
# Every component has its own export set (lib/cmake/coop/coop-<component>-targets.cmake); coopConfig.cmake
# loads the requested components and the components they need, and fails with a message naming a component
# that is unknown or was not installed. A board build installs the core only (component core); host builds
# install every component (hal_mujoco when MuJoCo was found).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(COOP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/coop)

# The components, each after the components it needs (coopConfig.cmake loads them in this order):
#   coop_component(<name> TARGETS <target>... [NEEDS <component>...] [PACKAGE <find_dependency arguments>...])
set(COOP_COMPONENTS "")
set(COOP_COMPONENT_TABLE "")
function(coop_component name)
  cmake_parse_arguments(ARG "" "" "TARGETS;NEEDS;PACKAGE" ${ARGN})
  set(COOP_COMPONENTS ${COOP_COMPONENTS} ${name} PARENT_SCOPE)
  set(COOP_COMPONENT_TABLE "${COOP_COMPONENT_TABLE}set(_coop_needs_${name} ${ARG_NEEDS})\nset(_coop_package_${name} ${ARG_PACKAGE})\n"
    PARENT_SCOPE)
  set(COOP_COMPONENT_${name}_TARGETS ${ARG_TARGETS} PARENT_SCOPE)
endfunction()

coop_component(core       TARGETS coop_core PACKAGE Eigen3 3.4 NO_MODULE)
coop_component(hal        TARGETS coop_hal NEEDS core)
coop_component(hal_sim    TARGETS coop_hal_sim NEEDS hal)
coop_component(hal_mjcf   TARGETS coop_hal_mjcf NEEDS core)
coop_component(hal_mujoco TARGETS coop_hal_mujoco NEEDS hal_sim hal_mjcf PACKAGE mujoco)
coop_component(posix      TARGETS coop_platform coop_platform_posix coop_hal_posix NEEDS hal PACKAGE Threads)
coop_component(fri        TARGETS coop_hal_fri coop_hal_fri_posix NEEDS hal)
coop_component(cia402     TARGETS coop_hal_cia402 coop_hal_cia402_posix NEEDS hal posix)
coop_component(can        TARGETS coop_hal_can coop_hal_can_posix NEEDS cia402)
coop_component(ethercat   TARGETS coop_hal_ethercat coop_hal_ethercat_posix NEEDS cia402)

# What this build installs: the core always; the rest on the host (a board build has no POSIX parts, and
# its hal is built for its tests only). A component is installed when all its targets exist.
set(COOP_INSTALLED_COMPONENTS core)
if(NOT COOP_BOARD)
  foreach(component IN LISTS COOP_COMPONENTS)
    set(complete TRUE)
    foreach(target IN LISTS COOP_COMPONENT_${component}_TARGETS)
      if(NOT TARGET ${target})
        set(complete FALSE)
      endif()
    endforeach()
    if(complete AND NOT component STREQUAL "core")
      list(APPEND COOP_INSTALLED_COMPONENTS ${component})
    endif()
  endforeach()
endif()

foreach(component IN LISTS COOP_INSTALLED_COMPONENTS)
  foreach(target IN LISTS COOP_COMPONENT_${component}_TARGETS)
    # coop_hal_fri_posix -> coop::hal_fri_posix, the name of the alias in this tree
    string(REGEX REPLACE "^coop_" "" export_name ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  endforeach()
  install(TARGETS ${COOP_COMPONENT_${component}_TARGETS} EXPORT coop_${component}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT coop_${component} NAMESPACE coop:: FILE coop-${component}-targets.cmake
    DESTINATION ${COOP_INSTALL_CMAKEDIR})
endforeach()

# Headers, with their paths as in the tree (coop/...).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/coop DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(NOT COOP_BOARD)
  set(coop_header_excludes "")
  if(NOT TARGET coop_hal_mujoco)
    set(coop_header_excludes PATTERN "mujoco_*.hpp" EXCLUDE)
  endif()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/hal/include/coop DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    ${coop_header_excludes})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/platform/include/coop ${PROJECT_SOURCE_DIR}/platform/posix/include/coop
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

# The CMake package: coopConfig.cmake (components) and its version (0.x: any 0.y >= the requested one).
configure_package_config_file(${PROJECT_SOURCE_DIR}/tools/cmake/coopConfig.cmake.in
  ${PROJECT_BINARY_DIR}/coopConfig.cmake INSTALL_DESTINATION ${COOP_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/coopConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/coopConfig.cmake ${PROJECT_BINARY_DIR}/coopConfigVersion.cmake
  DESTINATION ${COOP_INSTALL_CMAKEDIR})

# pkg-config: the core (pkg-config --cflags --libs coop). The paths are relative to the .pc file
# (${pcfiledir}), so cmake --install --prefix and a moved install work; absolute install dirs stay absolute.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(COOP_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH coop_pc_up /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
  string(REGEX REPLACE "/$" "" coop_pc_up "${coop_pc_up}")
  set(COOP_PC_PREFIX "\${pcfiledir}/${coop_pc_up}")
endif()
foreach(dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    set(COOP_PC_${dir} "${CMAKE_INSTALL_${dir}}")
  else()
    set(COOP_PC_${dir} "\${prefix}/${CMAKE_INSTALL_${dir}}")
  endif()
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/tools/cmake/coop.pc.in ${PROJECT_BINARY_DIR}/coop.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/coop.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
