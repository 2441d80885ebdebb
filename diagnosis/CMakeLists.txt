# bondlab::diagnosis — where the base law fails, which effect is missing (needs bondlab::calibration).
find_package(Threads REQUIRED)
bondlab_add_library(diagnosis src/segment_stats.cpp src/diagnose.cpp src/diagnosis_json.cpp src/where_they_differ.cpp
                    src/diagnosis_html.cpp src/diagnosis_text.cpp src/diagnosis_files.cpp)
target_link_libraries(bondlab_diagnosis PUBLIC bondlab::calibration nlohmann_json::nlohmann_json
                      PRIVATE Threads::Threads fmt::fmt)
