bondlab_add_test(dem_engine_tests SOURCES engine_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_protocol_tests SOURCES protocol_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_cli_tests SOURCES cli_test.cpp LIBRARIES bondlab::dem)
add_dependencies(dem_cli_tests bondlab)
