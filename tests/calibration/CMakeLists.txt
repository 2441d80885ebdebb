bondlab_add_test(calibration_loader_test SOURCES loader_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_fit_test SOURCES fit_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_cli_test SOURCES cli_test.cpp LIBRARIES bondlab::calibration nlohmann_json::nlohmann_json)
add_dependencies(calibration_cli_test bondlab)
