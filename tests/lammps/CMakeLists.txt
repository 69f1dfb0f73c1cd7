# tests of this folder are added by flowarrest_test(); see ../CMakeLists.txt
# They run LAMMPS (`lmp` on PATH, or $FLOWARREST_LMP) and fail when it is missing.
flowarrest_test(lammps_parity_test lammps
  contact_parity_test.cpp
  lammps_runner.cpp)
