bondlab_add_test(test_cli SOURCES test_rodtest_cli.cpp LIBRARIES nlohmann_json::nlohmann_json bondlab::contactlaw)
add_dependencies(test_cli bondlab)
if(TARGET bondlab_diagnosis)
  bondlab_add_test(test_diagnose_cli SOURCES test_diagnose_cli.cpp
                   LIBRARIES nlohmann_json::nlohmann_json bondlab::contactlaw)
  add_dependencies(test_diagnose_cli bondlab)
endif()
