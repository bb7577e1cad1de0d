# bench/scale's program: the multi-node harness of the tests (tests/support/cluster_sim.h)
# with the daemons' budget, slice and measured handling costs.
add_executable(vrc-bench-scale scale.cpp)
target_include_directories(vrc-bench-scale PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vrc-bench-scale PRIVATE vrc_master_core vrc_slave_core vrc_orbit_client vrc_transport CLI11::CLI11)

# bench/big-volume's dataset: a real volume resampled to gigabytes.
add_executable(vrc-bench-resample resample.cpp)
target_include_directories(vrc-bench-resample PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(vrc-bench-resample PRIVATE vrc_volume)
