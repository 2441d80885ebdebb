bondlab_add_test(dem_engine_tests SOURCES engine_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_effect_fast_path_tests SOURCES effect_fast_path_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_protocol_tests SOURCES protocol_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_analysis_tests SOURCES analysis_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_convergence_check_tests SOURCES convergence_check_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_campaign_file_tests SOURCES campaign_file_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_law_tests SOURCES law_test.cpp path_test.cpp rolling_test.cpp LIBRARIES bondlab::dem)
bondlab_add_test(dem_quasi_static_tests SOURCES quasi_static_test.cpp LIBRARIES bondlab::dem)
add_test(NAME DemOutput.ParaViewReadsDiscsAndContactNetwork
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/xdmf_paraview_test.sh $<TARGET_FILE:bondlab>)
set_tests_properties(DemOutput.ParaViewReadsDiscsAndContactNetwork PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# The example effect with a history variable, compiled in as a user's effect would be.
bondlab_add_test(dem_example_effect_tests SOURCES example_history_test.cpp
                 ${PROJECT_SOURCE_DIR}/examples/effects/cyclic_degradation.cpp LIBRARIES bondlab::dem)
# The writers' and readers' content tests read results.h5 with HDF5's own API and reach the
# checkpoint's private reader and writer (dem/src).
find_package(HDF5 REQUIRED COMPONENTS CXX)
bondlab_add_test(dem_files_tests SOURCES files_test.cpp LIBRARIES bondlab::dem ${HDF5_LIBRARIES})
target_include_directories(dem_files_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_include_directories(dem_files_tests PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
target_compile_definitions(dem_files_tests PRIVATE ${HDF5_DEFINITIONS})
