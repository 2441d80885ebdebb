if(TARGET bondlab::specimen)
  find_package(pagmo REQUIRED)
  bondlab_add_test(specimen_tests SOURCES unit_test.cpp fit_html_test.cpp diagnosis_unit_test.cpp diagnosis_html_test.cpp LIBRARIES bondlab::specimen Pagmo::pagmo)
endif()
