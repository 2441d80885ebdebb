bondlab_add_test(diagnosis_tests
  SOURCES diagnose_test.cpp segments_test.cpp lab_like_test.cpp ${PROJECT_SOURCE_DIR}/examples/effects/residual_hardening.cpp
  LIBRARIES bondlab::diagnosis)
bondlab_add_test(diagnosis_outlier_tests
  SOURCES outliers_loo_test.cpp
  LIBRARIES bondlab::diagnosis)
