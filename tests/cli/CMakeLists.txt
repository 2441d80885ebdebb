# End-to-end tests of the `bondlab` command line, one file per command (or family), all run through
# tests/support/run_logged.hpp. Each executable depends on bondlab, which it runs.
function(bondlab_add_cli_test name)
  bondlab_add_test(${name} ${ARGN})
  add_dependencies(${name} bondlab)
endfunction()

bondlab_add_cli_test(rodtest_cli_tests SOURCES rodtest_cli_test.cpp
                     LIBRARIES nlohmann_json::nlohmann_json bondlab::contactlaw)
bondlab_add_cli_test(calibrate_cli_tests SOURCES calibrate_cli_test.cpp
                     LIBRARIES bondlab::calibration nlohmann_json::nlohmann_json)
if(TARGET bondlab_diagnosis)
  bondlab_add_cli_test(diagnose_cli_tests SOURCES diagnose_cli_test.cpp
                       LIBRARIES nlohmann_json::nlohmann_json bondlab::contactlaw)
endif()
if(TARGET bondlab_dem)
  bondlab_add_cli_test(dem_cli_tests SOURCES dem_cli_test.cpp LIBRARIES nlohmann_json::nlohmann_json bondlab::dem)
  bondlab_add_cli_test(dem_law_cli_tests SOURCES dem_law_cli_test.cpp
                       LIBRARIES bondlab::dem nlohmann_json::nlohmann_json)
  bondlab_add_cli_test(campaign_cli_tests SOURCES campaign_cli_test.cpp
                       LIBRARIES nlohmann_json::nlohmann_json bondlab::dem)
  if(BONDLAB_HAVE_MPI)
    target_compile_definitions(campaign_cli_tests PRIVATE BONDLAB_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()
if(TARGET bondlab::specimen)
  bondlab_add_cli_test(specimen_cli_tests SOURCES specimen_cli_test.cpp
                       LIBRARIES bondlab::specimen nlohmann_json::nlohmann_json)
endif()
if(TARGET bondlab::specimen)
  # The hidden effect of the diagnosis's end-to-end test: one whose signature exceeds the scatter
  # between 200-disc specimens (docs/specimen.md, "Diagnosis").
  bondlab_add_cli_test(specimen_diagnose_cli_tests SOURCES specimen_diagnose_cli_test.cpp
                       LIBRARIES nlohmann_json::nlohmann_json)
endif()
