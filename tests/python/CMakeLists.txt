# The Python examples (examples/python/, docs/python.md) run as a user runs them: Debian's python3
# and numpy, the module from the build tree (PYTHONPATH=build/python). Each asserts its results
# against closed forms, the generators' truth or bondlab's own files, and exits non-zero otherwise.
if(NOT TARGET bondlab_python)
  return()
endif()
foreach(example laws_and_rod_tests calibrate_and_diagnose dem_forward_model)
  add_test(NAME python.${example}
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/examples/python/${example}.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.${example} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:bondlab_python>;OMP_NUM_THREADS=1")
endforeach()
# The progress callables of prepare, biaxial and campaign (a stop from the callable, resumed), and the
# errors: RuntimeError for failed runs, TypeError/ValueError naming the argument, file:line:column.
add_test(NAME python.progress_and_errors
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tests/python/test_progress_and_errors.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(python.progress_and_errors PROPERTIES TIMEOUT 300
                     ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:bondlab_python>;OMP_NUM_THREADS=1")
