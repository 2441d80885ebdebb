bondlab_add_test(test_contactlaw
  SOURCES test_envelope.cpp test_bond_law.cpp test_rod_test.cpp test_law_file.cpp test_effects.cpp test_one_law.cpp test_rod_path.cpp
  LIBRARIES bondlab::contactlaw)
