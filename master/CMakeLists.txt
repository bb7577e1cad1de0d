# The master's state machine (a library, so the multi-node tests drive the
# same code as the daemon) and its thin zmq_poll driver.
add_library(vrc_master_core STATIC brick_dealer.cpp brick_holdings.cpp frame_assembly.cpp job_checks.cpp job_summary.cpp
            master_admission.cpp master_core.cpp master_progress.cpp partition.cpp)
target_link_libraries(vrc_master_core PUBLIC vrc_proto)

add_executable(vrc-master main.cpp load_worker.cpp volume_store.cpp)
target_link_libraries(vrc-master PRIVATE vrc_master_core vrc_transport CLI11::CLI11)
