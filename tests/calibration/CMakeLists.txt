bondlab_add_test(calibration_loader_test SOURCES loader_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_fit_test SOURCES fit_test.cpp envelope_fit_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_cli_test SOURCES cli_test.cpp LIBRARIES bondlab::calibration nlohmann_json::nlohmann_json)
add_dependencies(calibration_cli_test bondlab)
bondlab_add_test(calibration_round_trip_test SOURCES round_trip_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_lab_like_test SOURCES lab_like_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_dense_logging_test SOURCES dense_logging_test.cpp LIBRARIES bondlab::calibration)
# The example effect with a history variable in the fitter, compiled in as a user's effect would be.
bondlab_add_test(calibration_example_effect_test SOURCES example_effect_fit_test.cpp
                 ${PROJECT_SOURCE_DIR}/examples/effects/cyclic_degradation.cpp LIBRARIES bondlab::calibration)
