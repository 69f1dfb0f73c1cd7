# libFuzzer targets for every reader (docs/fuzzing.md). Configured only with -DFLOWARREST_FUZZ=ON,
# in a build directory of its own and with clang:
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DFLOWARREST_FUZZ=ON -DFLOWARREST_TESTS=OFF \
#     -DFLOWARREST_BENCH=OFF -DFLOWARREST_NATIVE=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target flowarrest_fuzz      (or scripts/fuzz.sh, which runs them)
#
# Every target links the readers' sources compiled with -fsanitize=fuzzer-no-link,address,undefined
# (UBSan not recoverable: undefined behaviour aborts, so libFuzzer records it as a crash).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLOWARREST_FUZZ needs clang's libFuzzer: configure with CC=clang CXX=clang++"
                      " (Debian: clang and libclang-rt-14-dev)")
endif()

set(flowarrest_fuzz_compile_options
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
set(flowarrest_fuzz_link_options -fsanitize=fuzzer,address,undefined)

# The engine's sources that the readers need (their closure under linking), taken from the
# engine target's own list so that a renamed or removed file fails here, not at link time; only
# these are compiled again with the instrumentation (the whole engine would take four times as
# long on a small machine). A reader that starts to use another part of the engine shows up as an
# undefined reference when the targets link: add its source here.
set(flowarrest_fuzz_engine_sources
    box/box.cpp
    particles/particles.cpp
    particles/state_checks.cpp
    integrate/stress_controlled.cpp
    neighbor/displacement_bounds.cpp
    io/atomic_file.cpp
    io/config.cpp
    io/lammps_data.cpp
    io/snapshot_dump.cpp
    run/checkpoint.cpp
    run/sweep.cpp)
get_target_property(engine_sources flowarrest_engine SOURCES)
get_target_property(engine_dir flowarrest_engine SOURCE_DIR)
set(sources)
foreach(source IN LISTS flowarrest_fuzz_engine_sources)
  if(NOT source IN_LIST engine_sources)
    message(FATAL_ERROR "fuzz/CMakeLists.txt: ${source} is no longer a source of flowarrest_engine")
  endif()
  list(APPEND sources ${engine_dir}/${source})
endforeach()

# The same usage requirements as the engine (include path, libraries, EIGEN_DONT_VECTORIZE and
# the engine's options), read from its target rather than repeated here.
add_library(flowarrest_fuzz_engine STATIC ${sources} toml_impl.cpp)
set_source_files_properties(toml_impl.cpp PROPERTIES COMPILE_OPTIONS
  "-fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/ubsan_ignorelist.txt")
target_include_directories(flowarrest_fuzz_engine PUBLIC
  $<TARGET_PROPERTY:flowarrest_engine,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(flowarrest_fuzz_engine PUBLIC
  $<TARGET_PROPERTY:flowarrest_engine,INTERFACE_COMPILE_DEFINITIONS>)
target_compile_options(flowarrest_fuzz_engine PUBLIC
  $<TARGET_PROPERTY:flowarrest_engine,INTERFACE_COMPILE_OPTIONS> ${flowarrest_fuzz_compile_options})
get_target_property(engine_libraries flowarrest_engine LINK_LIBRARIES)
target_link_libraries(flowarrest_fuzz_engine PUBLIC ${engine_libraries})

set(flowarrest_fuzz_targets
    fuzz_config fuzz_lammps_data fuzz_dump fuzz_checkpoint fuzz_checkpoint_payload fuzz_sweep)
foreach(target IN LISTS flowarrest_fuzz_targets)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE flowarrest_fuzz_engine)
  target_link_options(${target} PRIVATE ${flowarrest_fuzz_link_options})
endforeach()
add_custom_target(flowarrest_fuzz DEPENDS ${flowarrest_fuzz_targets})
