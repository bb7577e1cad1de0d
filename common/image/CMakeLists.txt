# Image files. PNG goes through libpng. OpenImageIO (for EXR) maps and
# relocates some 260 libraries at start-up (0.4 s, 130 MB), so it lives in a
# module that vrc opens only when it writes an EXR. The build puts it where
# the install does, lib/vrc beside bin (exr_write.cpp looks there).
add_library(vrc_exr MODULE exr_module.cpp)
target_link_libraries(vrc_exr PRIVATE PkgConfig::OIIO)
set_target_properties(vrc_exr PROPERTIES CXX_VISIBILITY_PRESET hidden
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/vrc)
# Videos (MP4, WebM, GIF): FFmpeg's libraries in a module of their own, for the same reason.
add_library(vrc_video MODULE video_module.cpp)
target_link_libraries(vrc_video PRIVATE PkgConfig::LIBAV)
set_target_properties(vrc_video PROPERTIES CXX_VISIBILITY_PRESET hidden
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib/vrc)
add_library(vrc_image STATIC image_write.cpp png_write.cpp exr_write.cpp orientation_marker.cpp video_write.cpp)
target_link_libraries(vrc_image PUBLIC vrc_render PRIVATE PNG::PNG)
add_dependencies(vrc_image vrc_exr vrc_video)
# Reading images back, for tests.
add_library(vrc_image_read STATIC image_read.cpp)
target_include_directories(vrc_image_read PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrc_image_read PRIVATE PkgConfig::OIIO)
