# Proves that an installed bondlab works from another CMake project through find_package(bondlab).
add_test(NAME consumer.find_package_bondlab
         COMMAND ${CMAKE_COMMAND}
                 -DBONDLAB_BUILD_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/work
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(consumer.find_package_bondlab PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION "consumer ok")
