add_library(flowarrest_engine
  box/box.cpp
  particles/particles.cpp
  particles/initial_state.cpp
  particles/spatial_sort.cpp
  neighbor/neighbor_list.cpp
  contact/contact_history.cpp
  integrate/velocity_verlet.cpp
  measure/energy.cpp
  measure/stress.cpp
  io/atomic_file.cpp
  io/lammps_data.cpp
  run/simulation.cpp
  run/compaction.cpp
)
target_include_directories(flowarrest_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flowarrest_engine PUBLIC Eigen3::Eigen fmt::fmt)
