# bondlab::diagnosis — where the base law fails, which effect is missing (needs bondlab::calibration).
find_package(Threads REQUIRED)
add_library(bondlab_diagnosis src/extended_model.cpp src/segment_stats.cpp src/diagnose.cpp src/diagnosis_json.cpp)
add_library(bondlab::diagnosis ALIAS bondlab_diagnosis)
set_target_properties(bondlab_diagnosis PROPERTIES EXPORT_NAME diagnosis OUTPUT_NAME bondlab_diagnosis)
target_include_directories(bondlab_diagnosis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bondlab_diagnosis PUBLIC bondlab::calibration nlohmann_json::nlohmann_json
                      PRIVATE Threads::Threads bondlab_warnings)
install(TARGETS bondlab_diagnosis EXPORT bondlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
