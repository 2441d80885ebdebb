find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

bondlab_add_library(calibration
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
  src/synthetic.cpp
  src/outliers.cpp
  src/decimate.cpp
  src/extended_model.cpp
  src/effect_search.cpp
  src/rotation_fit.cpp
  src/rod_calibration.cpp
  src/rod_calibration_files.cpp)
# Threads: the bootstrap fits its resamples on a pool of std::jthread (bootstrap.cpp). The rod CSV is
# read by bondlab::common's CSV layer (fast-cpp-csv-parser).
find_package(Threads REQUIRED)
target_link_libraries(bondlab_calibration
  PUBLIC bondlab::contactlaw nlohmann_json::nlohmann_json
  PRIVATE Ceres::ceres Eigen3::Eigen Threads::Threads fmt::fmt)
