# The cluster's TOML config, its CURVE keys, endpoints and the limits.
add_library(vrc_config STATIC cluster_config.cpp config_keys.cpp curve_config.cpp endpoint.cpp)
target_include_directories(vrc_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vrc_config PUBLIC tomlplusplus::tomlplusplus spdlog::spdlog)
