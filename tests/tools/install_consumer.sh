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
# The Python package, where Debian's python3 looks under the prefix (site.getsitepackages), with
# nothing from the build on its path.
env -u PYTHONPATH /usr/bin/python3 - "$prefix" <<'PY'
import site, sys
prefix = sys.argv[1]
sys.path[:0] = site.getsitepackages([prefix])
import pomona
assert pomona.__file__.startswith(prefix), pomona.__file__
s = pomona.Scenario.load(prefix + "/share/pomona/scenarios/quickstart.yaml", seed=3)
f = pomona.render(s)
assert f["rgb"].shape == (480, 640, 3) and len(f["fruits"]) > 0
print("python: pomona imported from", pomona.__file__)
PY
# And for the default prefix, /usr/local, the same relative folder is on its path as it stands.
rel=$(cd "$prefix" && ls -d lib/python3*/dist-packages)
/usr/bin/python3 -c "import sys; assert '/usr/local/$rel' in sys.path, sys.path"
