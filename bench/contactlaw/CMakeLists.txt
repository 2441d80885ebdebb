add_executable(bench_bond_law bench_bond_law.cpp)
target_link_libraries(bench_bond_law PRIVATE bondlab::contactlaw benchmark::benchmark bondlab_warnings)
