# Support code shared by the subcommands (quantity options, plots, rod-test output).
add_library(bondlab_app_support STATIC command.cpp gnuplot.cpp rod_output.cpp)
target_include_directories(bondlab_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bondlab_app_support PUBLIC bondlab::contactlaw CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE bondlab_warnings)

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
target_link_libraries(bondlab PRIVATE bondlab_app_support bondlab_user_effects bondlab_warnings)
foreach(lib calibration diagnosis dem)
  if(TARGET bondlab::${lib})
    target_link_libraries(bondlab PRIVATE bondlab::${lib})
  endif()
endforeach()
# The biaxial output writer and the campaign (plan, runs, MPI queue, collected results) need dem.
if(TARGET bondlab_dem)
  target_sources(bondlab PRIVATE biaxial_output.cpp campaign_plan.cpp campaign_runner.cpp campaign_mpi.cpp
                                 campaign_collect.cpp campaign_measured.cpp campaign_results.cpp campaign_trends.cpp)
  target_link_libraries(bondlab PRIVATE toml11::toml11)
  # MPI is optional: without it `bondlab campaign` runs locally (--jobs, --only) and refuses mpirun.
  option(BONDLAB_WITH_MPI "Build bondlab campaign with MPI when CMake finds it" ON)
  if(BONDLAB_WITH_MPI)
    find_package(MPI COMPONENTS C)
  endif()
  if(BONDLAB_WITH_MPI AND MPI_C_FOUND)
    target_link_libraries(bondlab PRIVATE MPI::MPI_C)
    # The C API only: OpenMPI's and MPICH's mpi.h would pull in their deprecated C++ bindings.
    target_compile_definitions(bondlab PRIVATE BONDLAB_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
    set(BONDLAB_HAVE_MPI ON CACHE INTERNAL "bondlab campaign is built with MPI")
  else()
    set(BONDLAB_HAVE_MPI OFF CACHE INTERNAL "bondlab campaign is built with MPI")
  endif()
endif()
set_target_properties(bondlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS bondlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
