bondlab_add_test(common_tests SOURCES units_test.cpp atomic_file_test.cpp LIBRARIES bondlab::common)
bondlab_add_test(common_csv_table_tests SOURCES csv_table_test.cpp LIBRARIES bondlab::common)
bondlab_add_test(common_distributions_tests SOURCES distributions_test.cpp LIBRARIES bondlab::common)
