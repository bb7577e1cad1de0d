# Everything the daemons and the client share. OpenImageIO headers are slow to
# compile, so they stay in image_write.cpp alone.
add_library(vrc_common STATIC
  volume.cpp
  volume_io.cpp
  nrrd.cpp
  metaimage.cpp
  nifti.cpp
  raw_volume.cpp
  zlib_stream.cpp
  volume_checks.cpp
  volume_file.cpp
  text_header.cpp
)
target_include_directories(vrc_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(vrc_common PUBLIC glm::glm nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads
                      PRIVATE ZLIB::ZLIB OpenImageIO::OpenImageIO)
