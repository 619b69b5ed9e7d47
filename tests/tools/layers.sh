#!/usr/bin/env bash
# The layers' include rules (DESIGN.md): perception, planning and harvest include no sim header;
# planning includes no perception header; harvest includes no episode or tools header; only
# perception/a3n/ includes torch; the libraries include nothing from tools/.
#   layers.sh SOURCE_DIR
set -uo pipefail
cd "$1"
fail=0
check() {  # check DESCRIPTION PATTERN FOLDER... : no file under the folders includes PATTERN
  local what="$1" pattern="$2"
  shift 2
  local hits
  hits=$(grep -rnE "^#include [<\"]($pattern)" --include='*.h' --include='*.cc' "$@" 2>/dev/null)
  if [ -n "$hits" ]; then
    echo "layer rule broken: $what"
    echo "$hits"
    fail=1
  fi
}
check "perception includes sim" "sim/" perception
check "planning includes sim" "sim/" planning
check "harvest includes sim" "sim/" harvest
check "planning includes perception" "perception/" planning
check "harvest includes episode or tools" "episode/|tools/" harvest
check "a library includes tools" "tools/" common sim perception planning harvest episode
check "common includes a layer above it" "sim/|perception/|planning/|harvest/|episode/" common
hits=$(grep -rlnE '^#include [<"](torch/|ATen/|c10/)' --include='*.h' --include='*.cc' \
       common sim perception planning harvest episode tools | grep -v '^perception/a3n/')
if [ -n "$hits" ]; then echo "torch included outside perception/a3n/:"; echo "$hits"; fail=1; fi
hits=$(grep -rn 'TORCH_LIBRARIES' --include=CMakeLists.txt . | grep -v '^./perception/a3n/CMakeLists.txt' | grep -v '^./build')
if [ -n "$hits" ]; then echo "a target other than pomona::a3n links torch:"; echo "$hits"; fail=1; fi
[ $fail -eq 0 ] && echo "layers: all include rules hold"
exit $fail
