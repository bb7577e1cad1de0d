#!/usr/bin/env bash
# `cmake --install` into a scratch prefix gives the layout CMakeLists.txt
# promises, and the installed vrc finds its EXR and video modules there (not in
# the build tree: the modules are looked for beside the running program).
# usage: check_install.sh BUILD_DIR VOLUME
set -euo pipefail
build=$1 volume=$2
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > /dev/null
for f in bin/vrc bin/vrc-master bin/vrc-slave lib/vrc/libvrc_exr.so lib/vrc/libvrc_video.so lib/systemd/system/vrc-slave.service \
         share/vrc/configs/local.toml; do
  [[ -e $prefix/$f ]] || { echo "check_install: $f was not installed"; exit 1; }
done
"$prefix/bin/vrc" --version
# Runs from the prefix with the build tree out of reach of its module search.
"$prefix/bin/vrc" render "$volume" --size 16x16 --out "$prefix/x.exr" 2>&1
[[ -s $prefix/x.exr ]] || { echo "check_install: the installed vrc wrote no EXR"; exit 1; }
"$prefix/bin/vrc" render "$volume" --size 16x16 --frames 2 --out "$prefix/frames" --video "$prefix/x.mp4" 2>&1
[[ -s $prefix/x.mp4 ]] || { echo "check_install: the installed vrc wrote no video"; exit 1; }
echo "check_install: installed and ran from $prefix"
