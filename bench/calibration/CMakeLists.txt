add_executable(calibration_bench calibrate_bench.cpp)
target_link_libraries(calibration_bench PRIVATE bondlab::calibration benchmark::benchmark bondlab_warnings)
target_compile_definitions(calibration_bench PRIVATE BONDLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
