add_library(flowarrest_engine
  box/box.cpp
  particles/particles.cpp
  particles/initial_state.cpp
  particles/spatial_sort.cpp
  particles/state_checks.cpp
  neighbor/neighbor_list.cpp
  neighbor/displacement_bounds.cpp
  neighbor/candidate_pairs.cpp
  contact/contact_history.cpp
  contact/threaded_forces.cpp
  integrate/velocity_verlet.cpp
  integrate/stress_controlled.cpp
  measure/energy.cpp
  measure/stress.cpp
  measure/strain_rate.cpp
  measure/contact_network.cpp
  measure/packing.cpp
  measure/stress_invariants.cpp
  measure/fabric.cpp
  measure/arrest.cpp
  measure/net_strain_arrest.cpp
  measure/measurements.cpp
  io/atomic_file.cpp
  io/lammps_data.cpp
  run/simulation.cpp
  run/compaction.cpp
  run/run_files.cpp
  run/memory_estimate.cpp
  io/config.cpp run/timeseries.cpp io/snapshot_dump.cpp run/checkpoint.cpp run/protocol.cpp run/run_directory.cpp run/summary.cpp run/run_outcome.cpp run/health_check.cpp run/run_job.cpp run/sweep.cpp run/ensemble.cpp
)
target_include_directories(flowarrest_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flowarrest_engine PUBLIC Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_compile_definitions(flowarrest_engine PRIVATE FLOWARREST_VERSION="${PROJECT_VERSION}")
# The engine's vectors have three components: Eigen's SIMD packets of two only add shuffles
# there (measured: the force loop is ~10% faster with plain scalar code).
target_compile_definitions(flowarrest_engine PUBLIC EIGEN_DONT_VECTORIZE)
# -fno-math-errno: sqrt becomes one instruction (scalar or vector) instead of a call that may set
# errno (measured: the force loop 17% faster); nothing here reads errno. -fno-trapping-math: the
# contact law's Coulomb cap divides under a condition, which GCC may evaluate for every lane only
# if floating-point operations cannot trap; without it the law's loop stays scalar on AVX2, whose
# vector unit has no masked division (AVX-512 has). Nothing here enables floating-point traps,
# and no result changes: values are computed the same, only exception flags may differ.
# OpenMP (linked above) also honours `#pragma omp simd` (vectorised reductions).
target_compile_options(flowarrest_engine PUBLIC -fno-math-errno -fno-trapping-math)
