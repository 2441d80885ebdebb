add_library(bondlab_common
  src/units.cpp
  src/atomic_file.cpp
  src/input_error.cpp)
add_library(bondlab::common ALIAS bondlab_common)
set_target_properties(bondlab_common PROPERTIES EXPORT_NAME common OUTPUT_NAME bondlab_common)
target_include_directories(bondlab_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(bondlab_common PUBLIC cxx_std_20)
target_link_libraries(bondlab_common PRIVATE bondlab_warnings)
install(TARGETS bondlab_common EXPORT bondlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
