add_executable(vrc main.cpp cmd_render.cpp render_options.cpp)
target_include_directories(vrc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vrc PRIVATE vrc_image CLI11::CLI11)
