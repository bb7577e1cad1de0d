add_executable(vrc main.cpp cmd_render.cpp render_options.cpp
  cmd_keygen.cpp cmd_orbit.cpp cmd_status.cpp curve_flags.cpp frame_files.cpp interrupt.cpp local_cluster.cpp master_session.cpp orbit_report.cpp
  ownership_image.cpp progress_line.cpp)
target_include_directories(vrc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrc PRIVATE vrc_image vrc_transport CLI11::CLI11)
