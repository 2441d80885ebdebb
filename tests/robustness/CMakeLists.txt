# The bad-input corpus of the command line (exit codes, messages, nothing written) and the
# output-set machinery. Needs the DEM (tiny samples are written through its API).
if(TARGET bondlab_dem AND TARGET bondlab_calibration)
  bondlab_add_test(robustness_tests SOURCES bad_input_test.cpp output_set_test.cpp text_input_test.cpp
                   LIBRARIES bondlab::dem bondlab::common)
  add_dependencies(robustness_tests bondlab)
endif()
