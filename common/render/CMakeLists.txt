# Rendering: transfer functions and their presets, the camera, the ray
# caster and its CPU variants, pre-integration and the reference integrator.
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

add_library(vrc_render STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/tf_presets.cpp
  auto_transfer_function.cpp
  blend_modes.cpp
  camera.cpp
  cell_masks.cpp
  classification.cpp
  clear_reach.cpp
  cpu_variant.cpp
  frame_setup.cpp
  invisible_volume.cpp
  preintegration.cpp
  ray_caster.cpp
  ray_caster_v3.cpp
  ray_entry.cpp
  ray_footprint.cpp
  ray_frame_consts.cpp
  reference_render.cpp
  render_image.cpp
  render_settings.cpp
  render_stats.cpp
  tf_paraview.cpp
  tf_slicer.cpp
  transfer_function.cpp
  visible_box.cpp
)
# The ray loop at -O3: 698 M -> 662 M instructions and 71-72 ms -> 65-68 ms a
# frame of the sample CT (callgrind and pinned, same bytes). The cell masks
# too, whose min/max passes -O3 vectorises: with the bricks' block ranges a
# first frame of the CT (load, masks, render) 1.41 G -> 1.20 G instructions.
# And the footprint, whose per-pixel depth bounds -O3 vectorises: for the CT
# at 512x512 a frame's footprint 14.4 M -> 7.4 M instructions (2.0 M without
# the bounds). The rest of the project stays at -O2; the fuzz build keeps its -O1.
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT VRC_FUZZ)
  set_source_files_properties(ray_caster.cpp ray_caster_v3.cpp cell_masks.cpp ray_footprint.cpp
                              PROPERTIES COMPILE_OPTIONS -O3)
endif()
target_link_libraries(vrc_render PUBLIC vrc_volume nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
