# The DEM benchmark prints its figures (not a test). compare_lammps.sh runs it beside LAMMPS.
add_executable(dem_bench dem_bench.cpp)
target_link_libraries(dem_bench PRIVATE bondlab::dem bondlab_warnings)
