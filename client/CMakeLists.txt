# What `vrc bench accuracy` computes, apart from the command line: tests link it too.
add_library(vrc_accuracy STATIC accuracy_plot.cpp accuracy_report.cpp accuracy_sweep.cpp image_error.cpp)
target_include_directories(vrc_accuracy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrc_accuracy PUBLIC vrc_image)

# The orbit job's client core (sans-IO) and its progress display: the
# simulated cluster, bench/scale and the seeds' maker drive it too.
add_library(vrc_orbit_client STATIC frame_pixels.cpp orbit_client.cpp progress_line.cpp)
target_include_directories(vrc_orbit_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrc_orbit_client PUBLIC vrc_proto)

add_executable(vrc main.cpp cmd_render.cpp render_options.cpp
  cmd_bench_accuracy.cpp cmd_keygen.cpp cmd_orbit.cpp cmd_report.cpp cmd_status.cpp curve_flags.cpp frame_files.cpp orbit_flags.cpp interrupt.cpp
  local_cluster.cpp master_session.cpp orbit_page.cpp orbit_report.cpp ownership_image.cpp text_file.cpp)
target_include_directories(vrc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrc PRIVATE vrc_orbit_client vrc_accuracy vrc_image vrc_transport CLI11::CLI11)
