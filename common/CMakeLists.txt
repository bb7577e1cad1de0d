# Everything the daemons and the client share.
# Presets: configs/presets/*.json, embedded as strings.
file(GLOB VRC_PRESET_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/presets/*.json)
set(VRC_PRESET_ENTRIES "")
foreach(preset ${VRC_PRESET_FILES})
  get_filename_component(preset_name ${preset} NAME_WE)
  file(READ ${preset} preset_text)
  string(APPEND VRC_PRESET_ENTRIES "    {\"${preset_name}\", R\"vrcjson(${preset_text})vrcjson\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${preset})
endforeach()
configure_file(tf_presets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/tf_presets.cpp @ONLY)

add_library(vrc_common STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/tf_presets.cpp
  bricks.cpp
  camera.cpp
  cell_masks.cpp
  clear_reach.cpp
  classification.cpp
  cluster_config.cpp
  config_keys.cpp
  curve_config.cpp
  endpoint.cpp
  frame_setup.cpp
  ray_frame_consts.cpp
  ray_footprint.cpp
  preintegration.cpp
  cpu_variant.cpp
  dicom.cpp
  dicom_file.cpp
  dicom_slice.cpp
  ray_caster.cpp
  ray_caster_v3.cpp
  ray_entry.cpp
  reference_render.cpp
  render_image.cpp
  render_settings.cpp
  render_stats.cpp
  synthetic_volumes.cpp
  tf_paraview.cpp
  tf_slicer.cpp
  transfer_function.cpp
  visible_box.cpp
  volume.cpp
  volume_io.cpp
  invisible_volume.cpp
  modality.cpp
  nrrd.cpp
  orientation_marker.cpp
  patient_space.cpp
  metaimage.cpp
  nifti.cpp
  raw_volume.cpp
  zlib_stream.cpp
  volume_checks.cpp
  volume_file.cpp
  text_header.cpp
  path_confine.cpp
  heap_tuning.cpp
  isolated_call.cpp
)
target_include_directories(vrc_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# The ray loop at -O3: 698 M -> 662 M instructions and 71-72 ms -> 65-68 ms a
# frame of the sample CT (callgrind and pinned, same bytes). The cell masks
# and the block ranges too, whose min/max passes -O3 vectorises: a first
# frame of the CT (load, masks, render) 1.41 G -> 1.20 G instructions. And
# the footprint, whose per-pixel depth bounds -O3 vectorises: for the CT at
# 512x512 a frame's footprint 14.4 M -> 7.4 M instructions (2.0 M without the
# bounds). The rest of the project stays at -O2; the fuzz build keeps its -O1.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VRC_FUZZ)
  set_source_files_properties(ray_caster.cpp ray_caster_v3.cpp cell_masks.cpp bricks.cpp ray_footprint.cpp
                              PROPERTIES COMPILE_OPTIONS -O3)
endif()
target_link_libraries(vrc_common PUBLIC glm::glm nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads
                      PRIVATE ZLIB::ZLIB tomlplusplus::tomlplusplus gdcmMSFF)
target_include_directories(vrc_common PRIVATE ${GDCM_INCLUDE_DIRS})

# Image files. PNG goes through libpng. OpenImageIO (for EXR) maps and
# relocates some 260 libraries at start-up (0.4 s, 130 MB), so it lives in a
# module that vrc opens only when it writes an EXR, found beside the build's
# programs or in the install layout's lib/vrc (exr_write.cpp).
add_library(vrc_exr MODULE exr_module.cpp)
target_link_libraries(vrc_exr PRIVATE PkgConfig::OIIO)
set_target_properties(vrc_exr PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_library(vrc_image STATIC image_write.cpp png_write.cpp exr_write.cpp)
target_link_libraries(vrc_image PUBLIC vrc_common PRIVATE PNG::PNG ${CMAKE_DL_LIBS})
add_dependencies(vrc_image vrc_exr)
# Reading images back, for tests.
add_library(vrc_image_read STATIC image_read.cpp)
target_include_directories(vrc_image_read PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(vrc_image_read PRIVATE PkgConfig::OIIO)
