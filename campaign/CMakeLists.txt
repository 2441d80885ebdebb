# bondlab::campaign — tables of biaxial tests (plan, runs, MPI queue, collected results, envelopes,
# the paper's trends, comparison with measured curves, figures). The `campaign` command and the
# specimen-level calibration both run campaigns through this library.
bondlab_add_library(campaign
  src/plan.cpp
  src/runner.cpp
  src/mpi_queue.cpp
  src/collect.cpp
  src/results.cpp
  src/trends.cpp
  src/measured.cpp
  src/campaign.cpp
  src/campaign_html.cpp)
target_link_libraries(bondlab_campaign PUBLIC bondlab::dem nlohmann_json::nlohmann_json
                      PRIVATE toml11::toml11 fmt::fmt)
# MPI is optional: without it campaigns run locally (jobs, --only) and refuse mpirun.
option(BONDLAB_WITH_MPI "Build the campaign library with MPI when CMake finds it" ON)
if(BONDLAB_WITH_MPI)
  find_package(MPI COMPONENTS C)
endif()
if(BONDLAB_WITH_MPI AND MPI_C_FOUND)
  target_link_libraries(bondlab_campaign PRIVATE MPI::MPI_C)
  # The C API only: OpenMPI's and MPICH's mpi.h would pull in their deprecated C++ bindings.
  set_source_files_properties(src/mpi_queue.cpp PROPERTIES
    COMPILE_DEFINITIONS "BONDLAB_HAVE_MPI=1;OMPI_SKIP_MPICXX=1;MPICH_SKIP_MPICXX=1")
  set(BONDLAB_HAVE_MPI ON CACHE INTERNAL "the campaign library is built with MPI")
else()
  set(BONDLAB_HAVE_MPI OFF CACHE INTERNAL "the campaign library is built with MPI")
endif()
