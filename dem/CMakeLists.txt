find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(bondlab_dem
  src/engine.cpp
  src/grading.cpp
  src/config.cpp
  src/setup.cpp
  src/state.cpp
  src/state_h5.cpp
  src/sample_file.cpp
  src/preparation.cpp
  src/biaxial.cpp
  src/results.cpp)
add_library(bondlab::dem ALIAS bondlab_dem)
set_target_properties(bondlab_dem PROPERTIES EXPORT_NAME dem OUTPUT_NAME bondlab_dem)
target_include_directories(bondlab_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# HDF5 stays private: the public headers do not include it.
target_include_directories(bondlab_dem SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(bondlab_dem PRIVATE ${HDF5_DEFINITIONS})
# sqrt() of a distance is never negative: no errno branch in the contact loop.
target_compile_options(bondlab_dem PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)
target_link_libraries(bondlab_dem
  PUBLIC bondlab::contactlaw OpenMP::OpenMP_CXX
  PRIVATE ${HDF5_LIBRARIES} toml11::toml11 bondlab_warnings)
install(TARGETS bondlab_dem EXPORT bondlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
