# The slave's state machine (a library, so the multi-node tests drive the same
# code as the daemon) and its thin zmq_poll driver.
add_library(vrc_slave_core STATIC brick_database.cpp pixel_results.cpp ray_processes.cpp slave_core.cpp)
target_link_libraries(vrc_slave_core PUBLIC vrc_proto)

add_executable(vrc-slave main.cpp slave_sockets.cpp)
target_link_libraries(vrc-slave PRIVATE vrc_slave_core vrc_transport CLI11::CLI11)
