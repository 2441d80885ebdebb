# libFuzzer targets (BONDLAB_FUZZ=ON, clang): the loaders of every file a user hands to bondlab.
# Each target links only the library that holds its reader; scripts/fuzz.sh builds and runs them.
# The seed corpus is fuzz/corpus/<target>/.
#
# A new input: one NAME_fuzz.cpp beside these (accept, or throw InputError naming a line, and
# check what was accepted), a bondlab_add_fuzzer() line here, seeds in corpus/NAME/, its name in
# scripts/fuzz.sh's list, and its bad-input CTest cases in tests/robustness/ (as
# measured_input_test.cpp, path_input_test.cpp and free_input_test.cpp do).
function(bondlab_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

# The rod CSV loader is compiled on its own: the rest of the calibration library (Ceres) is not needed.
bondlab_add_fuzzer(rod_csv_fuzz SOURCES rod_csv_fuzz.cpp ${PROJECT_SOURCE_DIR}/calibration/src/dataset.cpp
                   LIBRARIES bondlab::contactlaw nlohmann_json::nlohmann_json)
target_include_directories(rod_csv_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/calibration/include)
bondlab_add_fuzzer(law_toml_fuzz SOURCES law_toml_fuzz.cpp LIBRARIES bondlab::contactlaw)
# The loading paths of `rodtest --path` (bondlab-path/1), read and run by the contact-law library.
bondlab_add_fuzzer(rod_path_fuzz SOURCES rod_path_fuzz.cpp LIBRARIES bondlab::contactlaw)
if(TARGET bondlab_dem)
  bondlab_add_fuzzer(dem_config_fuzz SOURCES dem_config_fuzz.cpp LIBRARIES bondlab::dem)
  # The measured curves of `campaign --measured`: its reader is compiled on its own (no MPI, no runs).
  bondlab_add_fuzzer(measured_csv_fuzz SOURCES measured_csv_fuzz.cpp ${PROJECT_SOURCE_DIR}/campaign/src/measured.cpp
                     LIBRARIES bondlab::dem)
  target_include_directories(measured_csv_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/campaign/include)
  # The --free / --set specifications of the specimen-level calibration: their parser compiled on its
  # own with the campaign plan's reader of configuration values (no pagmo, no runs).
  bondlab_add_fuzzer(free_spec_fuzz SOURCES free_spec_fuzz.cpp ${PROJECT_SOURCE_DIR}/specimen/src/free_parameter.cpp
                     ${PROJECT_SOURCE_DIR}/campaign/src/plan.cpp LIBRARIES bondlab::dem toml11::toml11)
  target_include_directories(free_spec_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/specimen/include
                             ${PROJECT_SOURCE_DIR}/campaign/include)
  bondlab_add_fuzzer(sample_file_fuzz SOURCES sample_file_fuzz.cpp LIBRARIES bondlab::dem)
  # Hostile content in well-formed, sealed files: writes them with libhdf5 and dem's private seal.
  find_package(HDF5 REQUIRED COMPONENTS CXX)
  bondlab_add_fuzzer(sample_content_fuzz SOURCES sample_content_fuzz.cpp LIBRARIES bondlab::dem ${HDF5_LIBRARIES})
  target_include_directories(sample_content_fuzz SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_include_directories(sample_content_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/dem/src)
  target_compile_definitions(sample_content_fuzz PRIVATE ${HDF5_DEFINITIONS}
    BONDLAB_FUZZ_SEED_SAMPLE="${PROJECT_SOURCE_DIR}/fuzz/corpus/sample_file/tiny_60_discs.h5")
endif()
