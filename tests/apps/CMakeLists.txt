bondlab_add_test(test_cli SOURCES test_rodtest_cli.cpp LIBRARIES nlohmann_json::nlohmann_json bondlab::contactlaw)
add_dependencies(test_cli bondlab)
