add_library(vrc_proto STATIC codec.cpp convert.cpp pixel_weights.cpp reject_log.cpp pixel_packing.cpp stats_json.cpp)
target_include_directories(vrc_proto PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(vrc_proto PUBLIC MSGPACK_NO_BOOST VRC_VERSION="${PROJECT_VERSION}")
target_link_libraries(vrc_proto PUBLIC vrc_common PRIVATE ZLIB::ZLIB)

# ZeroMQ sockets: only the daemons and the client link this.
add_library(vrc_transport STATIC transport.cpp daemon.cpp command_line.cpp
  curve_keys.cpp curve_security.cpp handshake_monitor.cpp zap_handler.cpp zap_policy.cpp)
target_link_libraries(vrc_transport PUBLIC vrc_proto cppzmq CLI11::CLI11 PRIVATE tomlplusplus::tomlplusplus)
# The weights' 16 <-> 32-bit loops, a pass over every pixel of every result
# and delivery, vectorised at -O3 (GCC 12 does not at -O2).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VRC_FUZZ)
  set_source_files_properties(pixel_weights.cpp PROPERTIES COMPILE_OPTIONS -O3)
endif()
