add_executable(flowarrest main.cpp demo_command.cpp run_command.cpp ensemble_command.cpp progress.cpp plot_command.cpp
  python_script.cpp signals.cpp)
target_link_libraries(flowarrest PRIVATE flowarrest_engine CLI11::CLI11)
target_compile_definitions(flowarrest PRIVATE FLOWARREST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS flowarrest RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/python/plot_run.py DESTINATION share/flowarrest/python)
install(FILES ${PROJECT_SOURCE_DIR}/python/ensemble_stats.py DESTINATION share/flowarrest/python)
# MPI (Debian's libopenmpi-dev) for `mpirun -n K flowarrest ensemble`; without it the ensemble
# runs on local cores and as job-array shards.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_sources(flowarrest PRIVATE mpi_queue.cpp)
  target_link_libraries(flowarrest PRIVATE MPI::MPI_C)
  # The C API only: Open MPI's deprecated C++ bindings would need libmpi_cxx.
  target_compile_definitions(flowarrest PRIVATE FLOWARREST_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
