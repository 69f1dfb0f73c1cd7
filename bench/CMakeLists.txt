# Benchmark programs (built when FLOWARREST_BENCH=ON); run_benchmark.sh drives them and LAMMPS.
add_executable(flowarrest_make_dense make_dense.cpp)
target_link_libraries(flowarrest_make_dense PRIVATE flowarrest_engine CLI11::CLI11)

add_executable(flowarrest_bench bench.cpp)
target_link_libraries(flowarrest_bench PRIVATE flowarrest_engine CLI11::CLI11)

add_executable(flowarrest_thread_costs thread_costs.cpp)
target_link_libraries(flowarrest_thread_costs PRIVATE fmt::fmt CLI11::CLI11 OpenMP::OpenMP_CXX)
