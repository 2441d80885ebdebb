bondlab_add_test(calibration_loader_tests SOURCES loader_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_fit_tests SOURCES fit_test.cpp envelope_fit_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_round_trip_tests SOURCES round_trip_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_lab_like_tests SOURCES lab_like_test.cpp LIBRARIES bondlab::calibration)
bondlab_add_test(calibration_dense_logging_tests SOURCES dense_logging_test.cpp LIBRARIES bondlab::calibration)
# The example effect with a history variable in the fitter, compiled in as a user's effect would be.
bondlab_add_test(calibration_example_effect_tests SOURCES example_effect_fit_test.cpp
                 ${PROJECT_SOURCE_DIR}/examples/effects/cyclic_degradation.cpp LIBRARIES bondlab::calibration)
