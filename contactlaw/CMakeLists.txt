add_library(bondlab_contactlaw
  src/parameters.cpp
  src/bond_law.cpp
  src/envelope.cpp
  src/rod_test.cpp
  src/rod_csv.cpp
  src/law_file.cpp
  src/extended_law.cpp
  src/effect_registry.cpp)
file(GLOB bondlab_builtin_effects CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/effects/*.cpp)
target_sources(bondlab_contactlaw PRIVATE ${bondlab_builtin_effects})
add_library(bondlab::contactlaw ALIAS bondlab_contactlaw)
set_target_properties(bondlab_contactlaw PROPERTIES EXPORT_NAME contactlaw OUTPUT_NAME bondlab_contactlaw)
target_include_directories(bondlab_contactlaw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(bondlab_contactlaw PUBLIC bondlab::common PRIVATE toml11::toml11 bondlab_warnings)
install(TARGETS bondlab_contactlaw EXPORT bondlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
