# The wire vocabulary: messages, their encoding, the pixels' packing and the
# statistics' JSON. No sockets: the sans-IO cores link this alone.
add_library(vrc_proto STATIC codec.cpp convert.cpp pixel_weights.cpp reject_log.cpp pixel_packing.cpp stats_json.cpp)
target_compile_definitions(vrc_proto PUBLIC MSGPACK_NO_BOOST VRC_VERSION="${PROJECT_VERSION}")
target_link_libraries(vrc_proto PUBLIC vrc_render vrc_config PRIVATE ZLIB::ZLIB PkgConfig::LZ4)
# The weights' 16 <-> 32-bit loops, a pass over every pixel of every result
# and delivery, vectorised at -O3 (GCC 12 does not at -O2).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VRC_FUZZ)
  set_source_files_properties(pixel_weights.cpp PROPERTIES COMPILE_OPTIONS -O3)
endif()
