bondlab_add_test(test_common SOURCES test_units.cpp test_atomic_file.cpp LIBRARIES bondlab::common)
