add_executable(bench_diagnose bench_diagnose.cpp)
target_link_libraries(bench_diagnose PRIVATE bondlab::diagnosis bondlab_warnings)
target_compile_definitions(bench_diagnose PRIVATE BONDLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
