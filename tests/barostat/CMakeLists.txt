# Tests of the stress-controlled cell (issue 3); added by flowarrest_test(), see ../CMakeLists.txt.
flowarrest_test(barostat_unit_test unit
  cell_flip_test.cpp
  strain_rate_test.cpp
  stress_controlled_unit_test.cpp)
flowarrest_test(barostat_validation_test validation
  elastic_solid_test.cpp
  conservation_test.cpp
  flip_invariance_test.cpp
  compaction_test.cpp)
# They run LAMMPS (`lmp` on PATH, or $FLOWARREST_LMP) and fail when it is missing.
flowarrest_test(barostat_lammps_test lammps
  nph_sphere_parity_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../lammps/lammps_runner.cpp)
if(TARGET barostat_lammps_test)
  target_include_directories(barostat_lammps_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../lammps)
endif()
