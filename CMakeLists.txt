cmake_minimum_required(VERSION 3.25)
project(vrc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Invariant 1 (DESIGN.md): a pixel is a pure function of its inputs on every
# slave, so floating point must not depend on the compiler's mood or the CPU:
# no contraction into FMA, no fast-math, no tuning for the build machine's CPU.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

# Fuzzing (scripts/fuzz): a separate build with clang, every library
# instrumented for libFuzzer and checked by AddressSanitizer and UBSan.
option(VRC_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang++)" OFF)
if(VRC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VRC_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # -O1 and line tables only: quicker to build, and the sanitizers' usual choice.
  set(CMAKE_CXX_FLAGS_RELEASE "-O1")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -gline-tables-only
                      -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/ubsan-ignore.txt)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(cppzmq REQUIRED)
find_package(GDCM REQUIRED)
# Debian's OpenImageIO CMake package names files of optional packages
# (opencv, the command-line tools); its pkg-config file does not.
find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Videos: FFmpeg (common/image/video_module.cpp alone includes it, and the tests' decoder).
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
# Results packed by LZ4 (proto/pixel_packing.cpp, cluster.pack_pixels).
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(doctest REQUIRED)

enable_testing()

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(net)
add_subdirectory(slave)
add_subdirectory(master)
add_subdirectory(client)
add_subdirectory(tests)
add_subdirectory(bench)

# `cmake --install build [--prefix P]`: the three programs in P/bin, the EXR
# module where they look for it (P/lib/vrc, exr_write.cpp), the slave's
# systemd unit where systemd looks under P (lib/systemd/system: its
# ExecStart names /usr/local/bin, the default prefix) and the example
# configs and presets in P/share/vrc.
if(NOT VRC_FUZZ)
  install(TARGETS vrc vrc-master vrc-slave RUNTIME DESTINATION bin)
  install(TARGETS vrc_exr vrc_video LIBRARY DESTINATION lib/vrc)
  install(FILES configs/vrc-slave.service DESTINATION lib/systemd/system)
  install(DIRECTORY configs/ DESTINATION share/vrc/configs PATTERN "*.service" EXCLUDE)
endif()
if(VRC_FUZZ)
  add_subdirectory(fuzz)
endif()
