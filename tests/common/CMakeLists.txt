bondlab_add_test(test_common SOURCES test_units.cpp test_atomic_file.cpp LIBRARIES bondlab::common)
bondlab_add_test(test_common_csv_table SOURCES test_csv_table.cpp LIBRARIES bondlab::common)
bondlab_add_test(test_common_distributions SOURCES test_distributions.cpp LIBRARIES bondlab::common)
