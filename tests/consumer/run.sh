#!/usr/bin/env bash
# Installs the build tree into a scratch prefix and builds and runs tests/consumer there.
# Fails when either program does (each checks its own answer).
set -euo pipefail
build=$1
work=$2/consumer
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > /dev/null
cmake -S "$(dirname "$0")" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/build" -j2 > /dev/null
"$work/build/consumer"
"$work/build/lagged_brachistochrone"
