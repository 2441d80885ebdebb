find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(bondlab_calibration
  src/dataset.cpp
  src/noise.cpp
  src/segments.cpp
  src/features.cpp
  src/law_model.cpp
  src/envelope_fit.cpp
  src/joint_fit.cpp
  src/uncertainty.cpp
  src/bootstrap.cpp
  src/calibrate.cpp
  src/report.cpp
  src/synthetic.cpp)
add_library(bondlab::calibration ALIAS bondlab_calibration)
set_target_properties(bondlab_calibration PROPERTIES EXPORT_NAME calibration OUTPUT_NAME bondlab_calibration)
target_include_directories(bondlab_calibration PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# fast-cpp-csv-parser is header-only (libfccp-dev); it uses threads for its asynchronous reads.
find_package(Threads REQUIRED)
target_link_libraries(bondlab_calibration
  PUBLIC bondlab::contactlaw nlohmann_json::nlohmann_json
  PRIVATE Ceres::ceres Eigen3::Eigen Threads::Threads bondlab_warnings)
install(TARGETS bondlab_calibration EXPORT bondlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
