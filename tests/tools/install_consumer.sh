#!/usr/bin/env bash
# Installs the build into a fresh prefix, builds tests/consumer against it (find_package(pomona
# CONFIG)) and runs one episode of the installed quickstart scenario with it, from a folder
# outside the source and build trees and with no POMONA_ASSET_DIR: the installed libraries must
# find their assets themselves.
#   install_consumer.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build="$1" src="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/pomona share/pomona/assets/robots/ur5/ur5.urdf share/pomona/scenarios/quickstart.yaml \
         include/pomona/episode/episode.h; do
  [ -e "$prefix/$f" ] || { echo "install: $f missing"; exit 1; }
done
[ ! -e "$prefix/include/pomona/sim/world_impl.h" ] || { echo "install: a private header was installed"; exit 1; }
cmake -S "$src/tests/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log"
cmake --build "$work/consumer" > "$work/build.log"
cd "$work"
unset POMONA_ASSET_DIR
"$work/consumer/harvest_one" "$prefix/share/pomona/scenarios/quickstart.yaml"
# The installed CLI finds the same assets.
"$prefix/bin/pomona" validate "$prefix/share/pomona/scenarios/quickstart.yaml"
