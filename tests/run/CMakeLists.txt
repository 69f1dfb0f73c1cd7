# Tests of `flowarrest run` (issue 5): config, outputs, protocol, resume, the program itself.
# Added by flowarrest_test(), see ../CMakeLists.txt.
flowarrest_test(run_unit_test unit
  config_test.cpp
  io_test.cpp
  memory_estimate_test.cpp
  run_directory_test.cpp
  sweep_test.cpp
  health_check_test.cpp)
target_compile_definitions(run_unit_test PRIVATE FLOWARREST_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
                                                FLOWARREST_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
flowarrest_test(run_validation_test validation
  protocol_test.cpp
  resume_test.cpp)
# Runs the built program.
flowarrest_test(run_cli_test unit
  cli_test.cpp)
target_compile_definitions(run_cli_test PRIVATE FLOWARREST_EXE="$<TARGET_FILE:flowarrest>")
add_dependencies(run_cli_test flowarrest)
# Runs LAMMPS (`lmp` on PATH, or $FLOWARREST_LMP) and fails when it is missing.
flowarrest_test(run_lammps_test lammps
  dump_lammps_test.cpp
  ../lammps/lammps_runner.cpp)
# Runs the built program's ensembles, on local workers, shards and mpirun (Debian's openmpi-bin).
flowarrest_test(ensemble_cli_test unit
  ensemble_cli_test.cpp)
target_compile_definitions(ensemble_cli_test PRIVATE FLOWARREST_EXE="$<TARGET_FILE:flowarrest>")
add_dependencies(ensemble_cli_test flowarrest)
# Health checks of runs that go wrong, through the built program.
flowarrest_test(health_cli_test unit
  health_cli_test.cpp)
target_compile_definitions(health_cli_test PRIVATE FLOWARREST_EXE="$<TARGET_FILE:flowarrest>")
add_dependencies(health_cli_test flowarrest)
