bondlab_add_test(test_diagnosis
  SOURCES test_diagnose.cpp test_segments.cpp test_lab_like.cpp ${PROJECT_SOURCE_DIR}/examples/effects/residual_hardening.cpp
  LIBRARIES bondlab::diagnosis)
bondlab_add_test(test_diagnosis_loo
  SOURCES test_outliers_loo.cpp
  LIBRARIES bondlab::diagnosis)
