# tests of this folder are added by flowarrest_test(); see ../CMakeLists.txt
flowarrest_test(measure_unit_test unit
  contact_network_test.cpp
  rattler_test.cpp
  arrest_test.cpp
  net_strain_arrest_test.cpp)
flowarrest_test(measure_validation_test validation
  synthetic_fabric_test.cpp
  contact_network_reuse_test.cpp)
# Runs LAMMPS (`lmp` on PATH, or $FLOWARREST_LMP) and fails when it is missing.
flowarrest_test(fabric_lammps_test lammps
  fabric_lammps_test.cpp
  ../lammps/lammps_runner.cpp)
