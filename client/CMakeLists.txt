add_executable(vrc main.cpp)
