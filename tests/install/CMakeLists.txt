# cmake --install + find_package(coop): install this build into a temporary prefix and build a
# consumer project against it (consumer/).
add_test(NAME coop_install_find_package
  COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-check
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DGENERATOR=${CMAKE_GENERATOR}
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DSANITIZE=${COOP_SANITIZERS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(coop_install_find_package PROPERTIES TIMEOUT 300 LABELS install)
