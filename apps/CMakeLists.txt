# Support code shared by the subcommands (quantity options, plots, rod-test output).
add_library(bondlab_app_support STATIC command.cpp rod_output.cpp)
# The biaxial test's progress bar and report (the command, and nothing else, prints them).
if(TARGET bondlab_dem)
  target_sources(bondlab_app_support PRIVATE progress_bar.cpp biaxial_report.cpp rodtest_path.cpp)
  target_link_libraries(bondlab_app_support PUBLIC bondlab::dem)
endif()
target_include_directories(bondlab_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bondlab_app_support PUBLIC bondlab::contactlaw CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE bondlab_warnings fmt::fmt)

# Every apps/<name>_command.cpp is a subcommand that registers itself; the libraries it needs are
# linked when they are part of the build.
file(GLOB bondlab_command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
# A command whose library is not part of this build is left out (diagnose needs calibration).
if(NOT TARGET bondlab_calibration)
  list(FILTER bondlab_command_sources EXCLUDE REGEX "(calibrate|diagnose|synth)_command[.]cpp$")
endif()
if(NOT TARGET bondlab_dem)
  list(FILTER bondlab_command_sources EXCLUDE REGEX "(prepare|biaxial|campaign)_command[.]cpp$")
endif()
add_executable(bondlab main.cpp ${bondlab_command_sources})
target_link_libraries(bondlab PRIVATE bondlab_app_support bondlab_user_effects bondlab_warnings fmt::fmt)
foreach(lib calibration diagnosis dem campaign specimen)
  if(TARGET bondlab::${lib})
    target_link_libraries(bondlab PRIVATE bondlab::${lib})
  endif()
endforeach()
# calibrate --triaxial and synth --kind triaxial: the specimen library (with the DEM).
if(TARGET bondlab::specimen)
  target_compile_definitions(bondlab PRIVATE BONDLAB_HAVE_SPECIMEN=1)
endif()
set_target_properties(bondlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS bondlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
