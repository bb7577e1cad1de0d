# The process and its files: the heap's tuning, calls isolated in a child,
# paths confined to a data root, its peak memory.
add_library(vrc_system STATIC heap_tuning.cpp isolated_call.cpp module_loader.cpp path_confine.cpp process_memory.cpp)
target_include_directories(vrc_system PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrc_system PUBLIC spdlog::spdlog PRIVATE ${CMAKE_DL_LIBS})
