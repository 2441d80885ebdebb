find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)

bondlab_add_library(dem
  src/engine.cpp
  src/neighbour_list.cpp
  src/thread_partition.cpp
  src/wall_forces.cpp
  src/step.cpp
  src/team_tuner.cpp
  src/grading.cpp
  src/config.cpp
  src/setup.cpp
  src/state.cpp
  src/state_h5.cpp
  src/h5_seal.cpp
  src/sample_file.cpp
  src/preparation.cpp
  src/biaxial.cpp
  src/checkpoint.cpp
  src/biaxial_summary.cpp
  src/biaxial_output.cpp
  src/convergence_check.cpp
  src/convergence_run.cpp
  src/law_choice.cpp
  src/results.cpp
  src/analysis.cpp
  src/campaign_file.cpp
  src/rod_engine.cpp
  src/validate.cpp)
# HDF5 stays private: the public headers do not include it.
target_include_directories(bondlab_dem SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(bondlab_dem PRIVATE ${HDF5_DEFINITIONS})
# sqrt() of a distance is never negative: no errno branch in the contact loop. No contraction of
# a*b+c into fused multiply-adds: the engine inlines the contact law in three places (one-range
# walk, multi-range walk, cross contacts) and its results are bit-identical on any thread count
# only if all three round alike, which -ffp-contract=fast (GNU dialect default) does not promise
# on FMA machines (-march=native, aarch64).
target_compile_options(bondlab_dem PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -ffp-contract=off>)
target_link_libraries(bondlab_dem
  PUBLIC bondlab::contactlaw bondlab::common nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE ${HDF5_LIBRARIES} toml11::toml11 fmt::fmt)
