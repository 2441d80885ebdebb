bondlab_add_test(contactlaw_tests
  SOURCES envelope_test.cpp bond_law_test.cpp rod_driver_test.cpp law_file_test.cpp effects_test.cpp one_law_test.cpp rod_path_test.cpp
  LIBRARIES bondlab::contactlaw)
