# Support code shared by the subcommands (quantity options, plots, rod-test output).
add_library(bondlab_app_support STATIC command.cpp gnuplot.cpp rod_output.cpp)
target_include_directories(bondlab_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bondlab_app_support PUBLIC bondlab::contactlaw CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE bondlab_warnings)

# Every apps/<name>_command.cpp is a subcommand that registers itself; the libraries it needs are
# linked when they are part of the build.
file(GLOB bondlab_command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(bondlab main.cpp ${bondlab_command_sources})
target_link_libraries(bondlab PRIVATE bondlab_app_support bondlab_user_effects bondlab_warnings)
foreach(lib calibration diagnosis dem)
  if(TARGET bondlab::${lib})
    target_link_libraries(bondlab PRIVATE bondlab::${lib})
  endif()
endforeach()
set_target_properties(bondlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS bondlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
