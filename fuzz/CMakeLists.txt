# libFuzzer targets (VRC_FUZZ=ON, clang++): one per decoder of outside input.
# scripts/fuzz builds them in build-fuzz/ and runs each for a bounded time on
# seeds make_seeds writes from real encodings.
function(vrc_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

vrc_fuzz_target(fuzz_decode vrc_proto)
vrc_fuzz_target(fuzz_master vrc_master_core)
vrc_fuzz_target(fuzz_slave vrc_slave_core)
vrc_fuzz_target(fuzz_volume vrc_volume)
vrc_fuzz_target(fuzz_client vrc_orbit_client)

add_executable(make_seeds make_seeds.cpp)
target_include_directories(make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(make_seeds PRIVATE vrc_master_core vrc_slave_core vrc_orbit_client ZLIB::ZLIB)
