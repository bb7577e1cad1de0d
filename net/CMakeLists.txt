# ZeroMQ sockets, CURVE and ZAP, and the daemons' plumbing (signals, the
# command line): only the daemons and the client link this.
add_library(vrc_transport STATIC transport.cpp daemon.cpp command_line.cpp
  curve_keys.cpp curve_security.cpp handshake_monitor.cpp zap_handler.cpp zap_policy.cpp)
target_link_libraries(vrc_transport PUBLIC vrc_proto cppzmq CLI11::CLI11)
