# The bad-input corpus of the command line (exit codes, messages, nothing written) and the
# output-set machinery. Needs the DEM (tiny samples are written through its API).
if(TARGET bondlab_dem AND TARGET bondlab_calibration)
  bondlab_add_test(robustness_tests SOURCES bad_input_test.cpp output_set_test.cpp text_input_test.cpp
                   LIBRARIES bondlab::dem bondlab::common)
  add_dependencies(robustness_tests bondlab)
  # Long jobs (issue 30): signals, one writer per output, one message per failure, campaigns
  # interrupted, ranks lost under mpirun; and the bad-input corpus of the inputs added since, each
  # with its fuzz target in fuzz/: the measured curves of campaign --measured and calibrate
  # --triaxial, the loading paths of rodtest --path, the --free specifications (the torsion columns
  # of the rod CSV are in tests/calibration/bad_inputs/).
  bondlab_add_test(reliability_tests SOURCES interrupt_test.cpp lock_test.cpp one_message_test.cpp
                   campaign_interrupt_test.cpp measured_input_test.cpp path_input_test.cpp
                   LIBRARIES bondlab::campaign)
  add_dependencies(reliability_tests bondlab)
  if(TARGET bondlab::specimen)
    target_sources(reliability_tests PRIVATE free_input_test.cpp)
    target_link_libraries(reliability_tests PRIVATE bondlab::specimen)
  endif()
  if(BONDLAB_HAVE_MPI)
    target_compile_definitions(reliability_tests PRIVATE BONDLAB_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()
