# What the daemons and the client share, a library a folder, each on the
# ones before it only: system <- volume <- render <- image, and config alone.
add_subdirectory(system)
add_subdirectory(config)
add_subdirectory(volume)
add_subdirectory(render)
add_subdirectory(image)
