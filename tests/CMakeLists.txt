find_package(GTest REQUIRED)
include(GoogleTest)

# flowarrest_test(NAME LABEL SOURCES...): one GoogleTest executable whose tests carry LABEL
# (unit, validation or lammps) so that `ctest -L` / `ctest -LE` can select them. With
# FLOWARREST_UNIT_TESTS_ONLY only the unit ones are built (the sanitized build, whose compile
# time CI pays).
function(flowarrest_test name label)
  if(FLOWARREST_UNIT_TESTS_ONLY AND NOT label STREQUAL "unit")
    return()
  endif()
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE flowarrest_engine GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FLOWARREST_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(unit)
add_subdirectory(validation)
add_subdirectory(lammps)
add_subdirectory(barostat)
add_subdirectory(measure)
add_subdirectory(run)

# The Python statistics layer (python/ensemble_stats.py) against values computed in its tests.
add_test(NAME python.ensemble_stats
         COMMAND /usr/bin/python3 -m unittest discover -s ${PROJECT_SOURCE_DIR}/python/tests -v)
# ~25 s on a loaded 2-core machine (52 tests, matplotlib figures among them); 120 s was passed
# once under two studies and a niced sanitizer run.
set_tests_properties(python.ensemble_stats PROPERTIES LABELS unit TIMEOUT 300)
